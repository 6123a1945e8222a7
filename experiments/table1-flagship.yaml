# Table 1's flagship LBF row at the paper's own settings (issue 19), and the dilemma on that task.
#
# Section 1, the faithful row (group `flagship`): 10x10-4p-4f-coop-10s exactly as paper-table1.yaml's
# LBF group: QMIX as trainers/qmix.yaml (the paper's table C.1), the paper's LBF condition
# (env_args.avail_actions: all, as EPyMARL's gym wrapper), 2,050,000 env steps, a test point every 50k
# with 100 episodes; w/o DSR is d = 10, w/ DSR is SW-UCB over {2, 4, 6, 8, 10} with c = 2 and w = 5000
# (the defaults); 5 seeds each. Nothing is tuned. The paper reports 0.338 ± 0.339 (w/o) and
# 0.798 ± 0.050 (w/), mean ± std over 5 seeds.
#
# One run is about 85-95 minutes of one core on a fast host (the 2-core machines here differ up to 3x),
# so the 10 runs take 8 hours or more with --workers 2 and the sweep is stopped and continued. Run folders live
# outside the work tree; each finished run's compact record (config, metrics, sight choices per log
# interval; tens of KB) is copied to the committed results folder, so a new machine reruns only what
# has no record there, and a kept machine continues its runs in progress from their checkpoints:
#
#   smaclite-train sweep experiments/table1-flagship.yaml --only 'flagship' --order seed --workers 2 \
#       --out ~/smaclite-runs/table1-flagship --results docs/results/table1-flagship/runs
#   smaclite-train report docs/results/table1-flagship/runs --out docs/results/table1-flagship
#
# --order seed runs seed 0 of both cells first, so a stopped study leaves equal seed counts per cell.
# Done: all 10 runs, 2.1-2.55 h each here, two at a time (results: docs/results/table1-flagship/).
# Next if time is left (not in this file, not started): the -6s row (d = 6 against DSR over {2, 4, 6}).
#
# The row at the paper's horizon, 5M steps in bfloat16 (issue 52), measured before any run: bfloat16 passed
# its equivalence check for QMIX (docs/results/precision-equivalence), so its cost was measured on this
# task with the row's settings (`--sight 10 --set precision=bfloat16 test_interval=50000 test_episodes=100
# env_args.avail_actions=all`, seeds 100 and 101, not study seeds; 2026-12-25, this 2-core machine):
#   one thread, beside another training run: 300,000 steps in 824 s (364 env steps/s with its test points)
#   two threads, alone on the machine:         150,000 steps in 318 s (472 env steps/s)
# So a 5M run is about 3.8 hours two at a time, or 2.9 hours alone on both cores (one thread alone is no
# faster: the whole loop's 499 steps/s of docs/speed.md). Neither fits a process here, which lives at
# most 3 hours, with any margin; the 5M runs are not started. MAPPO's 10M pilot (the issue's other
# branch) does not fit either: its 20.05M runs took about 8 hours in float32, and bfloat16 does not speed
# MAPPO up (0.97-1.08x, docs/speed.md).
#
# Section 2, the dilemma on that task with the fast learner (group `dilemma`): MAPPO as the CPU study
# (trainers/mappo.yaml with standardise_rewards: true, 50 test episodes, the package's valid-action LBF
# mask) on lbf-10x10-4p-4f-coop: d = 2, 6, 10, DSR over {2, ..., 10} (c = 2, w = 5000), the fixed
# schedule over {2, ..., 10}, and the controllers for rising returns (issue 21: learning progress and
# R-ed-UCB, their constants as chosen there on synthetic streams), 5 seeds each (35 runs, about 3-6
# minutes each here):
#   smaclite-train sweep experiments/table1-flagship.yaml --only dilemma --order seed --workers 2 \
#       --out ~/smaclite-runs/table1-flagship --results docs/results/table1-flagship/runs
# Budget, chosen before the study from a one-seed pilot (seed 100, not a study seed) of d = 6 and d = 10
# run to 500k steps with a test point (50 episodes) every 100k (2026-12-16, this 2-core machine):
#   step       100k   200k   300k   400k   500k
#   d = 6      0.19   0.37   0.47   0.63   0.75
#   d = 10     0.08   0.29   0.46   0.40   0.76
# The smallest budget at which the better of the two ends at a test return of at least 0.6 is 400k
# (d = 6: 0.63), so t_max is 400,000, with test and log points every 40k (10 per run, as the CPU study).
# The same pilot under the paper's condition (env_args.avail_actions: all) did not learn within that
# budget (d = 6: 0.02, 0.01, 0.04, 0.02 at 100k-400k; d = 10: 0.02, 0.01, 0.01, 0.02), as the CPU study
# found on the 8x8 task, so the group has no second copy under avail_actions: all.
name: table1-flagship
description: QMIX without and with DSR on lbf-10x10-4p-4f-coop at the paper's settings (Table 1's flagship row)
seeds: 5
groups:
  - name: flagship
    scenarios: [lbf-10x10-4p-4f-coop]
    trainers: [qmix]
    variants: [sight=10, sight=10+dsr]
    t_max: 2050000
    overrides: {test_interval: 50000, test_episodes: 100, env_args.avail_actions: all}
  - name: dilemma
    scenarios: [lbf-10x10-4p-4f-coop]
    trainers: [mappo]
    variants: [sight=2, sight=6, sight=10, sight=10+dsr, "schedule=2,4,6,8,10", sight=10+dsr+controller=progress,
               sight=10+dsr+controller=rising]
    t_max: 400000
    overrides: {standardise_rewards: true, test_episodes: 50, test_interval: 40000, log_interval: 40000}
