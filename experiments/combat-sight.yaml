# Seeing the whole map on a combat map (issue 20, section 1): does d = 21 end below d = 9, as in the
# paper's QMIX runs (Table 1: 8m_vs_9m 0.452 at d = 9, 0.120 at d = 21), and does DSR over
# {3, 6, ..., 21} close the gap (paper: 0.472)?
#
# Learner: MAPPO as the CPU study's combat group (experiments/cpu-dilemma.yaml): trainers/mappo.yaml
# (the paper's table C.5, LBF column, for combat maps) with standardise_rewards: true, 50 test episodes.
# Cells: d = 9, d = 21, DSR over {3, 6, ..., 21} (SW-UCB, c = 2, w = 5000); 5 seeds each.
#
# Budget, from one-seed pilots of d = 9 (seed 100, never a study seed), run before this file's study:
#   8m_vs_9m, this config:        test win rate 0.00 at 1.0M, 0.02 at 1.5M, 0.04 at 2.0M; test return
#                                 (of 20) 9.2 at 1M, 10.4 at 2M, still rising slowly. About 19 minutes
#                                 of one core for 2M steps (1,750 env steps/s).
#   3s_vs_5z, this config:        win 0.00 at 2.0M, return 6.7.
#   MMM2, this config:            win 0.00 at 0.6M, return 9.0 (stopped there).
#   8m_vs_9m, EPyMARL's MAPPO values (lr 5e-4, entropy_coef 0.01): return 8.35 at 0.6M, win 0.00 (no
#                                 better than this config at the same step; see the report for its end).
# Each pilot: smaclite-train MAP mappo --sight 9 --seed 100 --t-max 2000000 --set standardise_rewards=true
# test_episodes=50 test_interval=100000 log_interval=100000 (plus lr=0.0005 entropy_coef=0.01 for the second).
# No pilot reached the issue's win rate of 0.5 within its cap of 2M steps, so the budget is the cap,
# 2M steps, and the study's metric is the test return (the report gives the win rate too): MAPPO
# learns 8m_vs_9m's return here (1.7 at the start, 10.4 at 2M) but rarely wins it at this budget.
# The question stays the paper's: does d = 21 end below d = 9, and does DSR close the gap? If d = 21
# does not hurt, one diagnostic seed says why (observation scale: distances / 9 reach 2.3 at d = 21;
# units seen; the concatenated-observation state's size).
#
# 15 runs of about 19 core-minutes each: about 2.5 hours with --workers 2 on an idle 2-core machine.
#
#   smaclite-train sweep experiments/combat-sight.yaml --order seed --workers 2 \
#       --out ~/smaclite-runs/combat-sight --results docs/results/combat-sight/runs
#   smaclite-train report docs/results/combat-sight/runs --out docs/results/combat-sight \
#       --metric test/return_mean --metric test/win_rate
#
# --order seed runs seed 0 of every cell first, so a stopped study leaves equal seed counts per cell.
# Scheduled after section 2 if time is left (not yet in this file): MMM2 the same way.
name: combat-sight
description: MAPPO on 8m_vs_9m at d = 9, d = 21 and DSR over {3, ..., 21} (issue 20, section 1)
seeds: 5
overrides: {standardise_rewards: true, test_episodes: 50}
groups:
  - name: 8m_vs_9m
    scenarios: [8m_vs_9m]
    trainers: [mappo]
    variants: [sight=9, sight=21, sight=21+dsr]
    t_max: 2000000
    overrides: {test_interval: 100000, log_interval: 100000, save_interval: 100000}
