# Our learners against a reference implementation on identical tasks, hyperparameters and budgets
# (issue 35, section 3). The reference is pymarlzooplus 1.1.0 (EPyMARL's q_learner, ppo_learner and
# gymma) in its own venv, run by benchmarks/reference/reference.py on lbforaging's own id of the same
# task; its runs are written beside this sweep's as the method `pymarlzooplus-<trainer>+sight=<d>`.
# Before any learning run, tests/test_reference.py showed the two learners' arithmetic equal (losses,
# gradients and weights after two updates on the same batch, to 1e-5) and tests/test_lbf.py the two
# envs equal (the same observations, rewards and ends under the same seeds and actions).
#
# Group `qmix-lbf8`, the lead of the issue: QMIX as trainers/qmix.yaml's LBF column on
# lbf-8x8-2p-2f-coop at d = 8 (the whole field, lbforaging's Foraging-8x8-2p-2f-coop-v3), every action
# reported available (env_args.avail_actions: all, as EPyMARL's gymma), 1,000,000 env steps, a test
# point (100 episodes) every 50k, 3 seeds a cell. Two cells of ours, because the one rule found to
# differ is what a timeout is: EPyMARL's gymma reports no truncation, so there a timeout is a
# terminal (no bootstrap), where this package bootstraps through it by default. `+timeout_terminal`
# is ours under the reference's rule; `qmix+sight=8` ours as the package trains by default.
# Nothing is tuned: the budget and settings are the issue's.
#
#   smaclite-train sweep experiments/learner-fidelity.yaml --only qmix-lbf8 --order seed --workers 2 \
#       --out ~/smaclite-runs/learner-fidelity --results docs/results/learner-fidelity/runs
#   for s in 0 1 2; do python benchmarks/reference/reference.py run lbf-8x8-2p-2f-coop qmix --seed $s \
#       --t-max 1000000 --set env_args.avail_actions=all --set timeout_as_terminal=true \
#       --out ~/smaclite-runs/learner-fidelity; done     # then copy each run's record to runs/
#   smaclite-train report docs/results/learner-fidelity/runs --out docs/results/learner-fidelity
#
# One reference run of 1M steps is 42-110 minutes of one core here (2,512 s on a fast host, 6,629 s on a
# slow one beside other studies), one of ours 29-45 minutes (1,729 s on the fast host).
#
# Group `mappo-lbf8`, the PPO task: MAPPO as trainers/mappo.yaml's LBF column (the paper's table C.5,
# rewards not standardised) on the same task, the same conditions (every action available, a timeout
# a terminal as in gymma), 1,000,000 env steps, a test point (100 episodes) every 50k, 3 seeds a side.
# Chosen by a pilot of ours before the study (seed 100, not a study seed; 2026-12-22), which learns
# within the budget:
#   step (k)   300   400   500   550   600   650   700   800  1000
#   seed 100  0.015 0.040 0.065 0.190 0.435 0.725 0.950 0.990 0.990    test return
#   smaclite-train lbf-8x8-2p-2f-coop mappo --seed 100 --t-max 1000000 --set env_args.avail_actions=all \
#       --set timeout_as_terminal=true --set test_interval=50000 --set test_episodes=100   # 13 minutes
# Its runs (ours by the sweep with --only mappo-lbf8, the reference as above with `mappo`) are made on
# commit 242c0df, after the QMIX group's frozen 0662764 (which has no such group); a MAPPO run of ours
# is 4-6 minutes of one core here, the reference's about 20.
#
# Not in this file: QMIX on Table 1's 10x10-4p-2f-10s. Its one-seed pilot of ours (seed 100, not a study
# seed; 2026-12-24) did not pass a test return of 0.8 within 2M (0.451 at 2M, peak 0.517 at 1.95M), so
# the task's budget would be the whole 2M, and a reference run of 2M there is at least 3.9 hours of one
# uninterrupted process (141 env steps/s pinned to one core, `reference.py bench lbf-10x10-4p-2f qmix`),
# longer than any process lives on this machine; the reference cannot be continued exactly after a stop.
name: learner-fidelity
description: QMIX against pymarlzooplus's (EPyMARL's) on identical LBF tasks, settings and budgets
seeds: 3
groups:
  - name: qmix-lbf8
    scenarios: [lbf-8x8-2p-2f-coop]
    trainers: [qmix]
    variants: [sight=8+timeout_terminal, sight=8]
    t_max: 1000000
    overrides: {env_args.avail_actions: all, test_interval: 50000, test_episodes: 100}
  - name: mappo-lbf8
    scenarios: [lbf-8x8-2p-2f-coop]
    trainers: [mappo]
    variants: [sight=8+timeout_terminal]
    t_max: 1000000
    overrides: {env_args.avail_actions: all, test_interval: 50000, test_episodes: 100}
