# Does `precision: bfloat16` learn what float32 learns (issue 50)? The same tasks, settings and seeds in
# both precisions; the float32 side is each task's committed record where one exists on this simulator.
# tests/test_precision.py already holds each learner's update to bfloat16's roundoff on one batch; this
# is the check over whole runs. Nothing is tuned: the tasks, budgets and seeds are the issue's, fixed
# before any run.
#
# Group `qmix-lbf8`: the learner-fidelity task (experiments/learner-fidelity.yaml, group qmix-lbf8):
# QMIX as trainers/qmix.yaml's LBF column on lbf-8x8-2p-2f-coop at d = 8, every action available,
# EPyMARL's timeout rule, 1,000,000 env steps, 100 test episodes every 50k, seeds 0-2. Its float32 twin,
# `qmix+sight=8+timeout_terminal`, is docs/results/learner-fidelity/runs (seeds 0-2, same settings).
# Group `mappo-lbf8`: the same for MAPPO (learner-fidelity's group mappo-lbf8), seeds 0-2.
# Group `im_qatten-dtsz`: IM-Qatten on dt-sz as dt-head-to-head's `default` cell (2-4 a side, the
# scripted side one unit short, width 64, 200k steps, 96 test episodes every 20k; the task on which it
# learns within the budget), seed 0, in float32 and in bfloat16: its float32 record there predates the
# scan-range mend, so both sides run here on one commit.
#
# What decides it: per group, the IQM of the final test return (win rate for dt-sz) with rliable's 95%
# interval in each precision and P(bfloat16 > float32) with its interval (the report pairs every `+bf16`
# method with its float32 twin); bfloat16 learns the same where that interval covers 0.5 and the curves
# overlap within their seeds' spread. If it does not, precision stays opt-in and the docs say where.
#
# Cost here: a float32 QMIX run of 1M on this task is 29-45 minutes of one core; a bfloat16 one is
# expected near two thirds of that (its update 1.7-2.0x faster); a MAPPO run 4-6 minutes; an IM-Qatten
# run of 200k about 40 minutes in float32 (81-93 env steps/s) and 20-25 in bfloat16.
#
#   smaclite-train sweep experiments/precision-equivalence.yaml --order seed --workers 2 \
#       --out ~/smaclite-runs/precision-equivalence --results docs/results/precision-equivalence/runs
#   cp -r docs/results/learner-fidelity/runs/lbf-8x8-2p-2f-coop/qmix+sight=8+timeout_terminal \
#       docs/results/learner-fidelity/runs/lbf-8x8-2p-2f-coop/mappo+sight=8+timeout_terminal \
#       docs/results/precision-equivalence/runs/lbf-8x8-2p-2f-coop/      # the float32 twins
#   smaclite-train report docs/results/precision-equivalence/runs --out docs/results/precision-equivalence
name: precision-equivalence
description: bfloat16 products against float32 over whole runs (QMIX and MAPPO on LBF 8x8, IM-Qatten on dt-sz)
seeds: 3
groups:
  - name: qmix-lbf8
    scenarios: [lbf-8x8-2p-2f-coop]
    trainers: [qmix]
    variants: [sight=8+timeout_terminal+bf16]
    t_max: 1000000
    overrides: {env_args.avail_actions: all, test_interval: 50000, test_episodes: 100}
  - name: mappo-lbf8
    scenarios: [lbf-8x8-2p-2f-coop]
    trainers: [mappo]
    variants: [sight=8+timeout_terminal+bf16]
    t_max: 1000000
    overrides: {env_args.avail_actions: all, test_interval: 50000, test_episodes: 100}
  - name: im_qatten-dtsz
    scenarios: [dt-sz]
    trainers: [im_qatten]
    variants: [default, bf16]
    seeds: [0]
    t_max: 200000
    overrides: {attn_embed_dim: 64, hypernet_embed: 64, test_episodes: 96, test_interval: 20000,
                log_interval: 20000, save_interval: 20000, test_generalisation: true,
                "env_args.groups": [{types: [stalker, zealot], size: [2, 8]}], env_args.train_sizes: [2, 3, 4],
                env_args.test_sizes: [5, 6], env_args.enemy_handicap: 1}
