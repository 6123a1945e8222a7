# The paper's SMAC claim on the map where this simulator learns like StarCraft II (issue 49): on 3s_vs_5z
# a full sight range hurts QMIX and DSR recovers it. The paper's Table 1 (test win rate, 5 seeds):
#   -9s  (DSR over {3, 6, 9})          w/o 0.716 ± 0.143   w/ 0.676 ± 0.065
#   -15s (DSR over {3, 6, ..., 15})    w/o 0.498 ± 0.409   w/ 0.660 ± 0.081
#   -21s (DSR over {3, 6, ..., 21})    w/o 0.292 ± 0.260   w/ 0.712 ± 0.110
#
# Settings, fixed before any study run: QMIX exactly as the combat calibration's 3s_vs_5z runs
# (experiments/combat-calibration.yaml, whose d = 9 seeds 0-2 are this study's d = 9 seeds 0-2):
# trainers/qmix.yaml's SMAC column (the paper's table C.1), SMAC's action mask, EPyMARL's timeout rule
# (`+timeout_terminal`), 2M env steps, 100 test episodes every 100k, float32 on the CPU, one thread.
# DSR: SW-UCB with c = 2 and w = 5000 (the defaults) over the paper's set ending at the setting's d,
# returns divided by the map's return_scale 20 (SMAC's won-battle reward) as the paper.
#
# Order of priority (groups): d21 (d = 21 and DSR over {3, ..., 21}), then d9 (seeds 3 and 4 of d = 9:
# its seeds 0-2 are the combat calibration's 3s_vs_5z records, copied into this study's runs/, which a
# sweep with --results skips) and d9-dsr (DSR over {3, 6, 9}), then d15 (d = 15 and DSR over
# {3, ..., 15}). --order seed advances a group's cells together.
#
# Check 1, do the ranges differ on this map? (`python benchmarks/sight_shares.py 3s_vs_5z`, 100 episodes
# a policy, seed 4321; the share of the other live allies and of the live enemies inside a live agent's
# sight, centre distance < d, mean over agent-steps, on the states each policy visits):
#   policy (win rate)         allies in sight at d = 3 / 6 / 9 / 15 / 21       enemies in sight at d = 3 / 6 / 9 / 15 / 21
#   random (0.00)             0.30 / 0.67 / 0.86 / 0.98 / 1.00             0.32 / 0.51 / 0.70 / 0.98 / 1.00
#   stop (0.00)               1.00 / 1.00 / 1.00 / 1.00 / 1.00             0.67 / 0.79 / 0.87 / 0.99 / 1.00
#   attack_nearest (0.00)     1.00 / 1.00 / 1.00 / 1.00 / 1.00             0.75 / 0.88 / 0.92 / 0.99 / 1.00
#   focus_fire (0.00)         1.00 / 1.00 / 1.00 / 1.00 / 1.00             0.75 / 0.88 / 0.92 / 0.99 / 1.00
#   kite (0.99)               0.47 / 0.54 / 0.66 / 0.91 / 0.94             0.35 / 0.68 / 0.84 / 0.94 / 0.96
#   QMIX d = 9, 200k (0.00)   0.26 / 0.45 / 0.62 / 0.81 / 0.92             0.34 / 0.52 / 0.67 / 0.85 / 0.93
# (the last row: check 2's model at 200k, with the test epsilon 0.05 at its own d = 9.) The ranges
# differ here. On the policy that wins (kiting, what the calibration's QMIX learns from about 500k)
# d = 21 shows 0.96 of the enemies and 0.94 of the allies where d = 9 shows 0.84 and 0.66; QMIX's own
# policy at 200k, spread wider than any scripted one, sees 0.67 of the enemies and 0.62 of the allies
# at d = 9 and 0.93 and 0.92 at d = 21. Only while the stalkers stand and trade (stop,
# attack_nearest, focus_fire) does d = 9 already see every ally and 0.87-0.92 of the enemies. d = 15
# and d = 21 differ by 0.02-0.11, much less than d = 9 and d = 21, so the -15s and -21s rows should
# look alike here. At d = 21 the distance features (divided by 9, as SMAC) reach 2.3 where d = 9
# keeps them below 1. The calibration's trained 2M models are not on this machine (its run folders did
# not survive); a trained d = 9 model's row is added from the first finished 2M d = 9 model of this study.
# Check 1 on the study's own trained models (`--run RUN --model M --ranges 3 6 9 15 21`, same seed; each
# model at its own acting range, the test epsilon 0.05), added once the first d = 21 runs had finished:
#   model (win rate)              allies in sight at d = 3 / 6 / 9 / 15 / 21   enemies in sight at d = 3 / 6 / 9 / 15 / 21
#   d = 21 seed 0, 200k (0.00)    0.45 / 0.59 / 0.73 / 0.90 / 0.99             0.34 / 0.53 / 0.72 / 0.93 / 0.99
#   d = 21 seed 0, 1.0M (0.03)    0.30 / 0.52 / 0.69 / 0.91 / 0.99             0.32 / 0.57 / 0.71 / 0.91 / 1.00
#   d = 21 seed 0, 1.5M (0.45)    0.53 / 0.78 / 0.92 / 0.99 / 1.00             0.39 / 0.76 / 0.90 / 0.99 / 1.00
#   d = 21 seed 0, 2M (0.94)      0.66 / 0.93 / 0.98 / 1.00 / 1.00             0.46 / 0.87 / 0.96 / 1.00 / 1.00
#   d = 21 seed 1, 2M (0.67)      0.76 / 0.98 / 1.00 / 1.00 / 1.00             0.47 / 0.94 / 0.99 / 1.00 / 1.00
#   DSR-21 seed 0, 2M, d = 15 (0.96) 0.73 / 0.93 / 0.97 / 1.00 / 1.00          0.47 / 0.90 / 0.96 / 1.00 / 1.00
# While the full range's QMIX has not yet learned (to 1M) its units spread out, and d = 9 would show
# 0.69-0.73 of what d = 21 shows; as it learns to win it pulls the fight together, and its 2M policies
# (and DSR's) keep every unit within 9 of each other nearly always (0.96-1.00 in sight at d = 9). So on
# this map the ranges differ in the states of a learning policy, not in those of a learned one: d = 21
# can only hurt while QMIX learns, which is where the first seeds differ (when they learn, not where they end).
# Check 2, does the study's commit play the calibration's games? QMIX at d = 9, seed 0, on the study's
# commit to 200k: its test points at steps 38, 100,014 and 200,051 equal
# the calibration's record exactly (return mean and std, episode length, win rate, training episodes), and
# its config.yaml differs from the record's in t_max only (commit 3150ed9, after the scan-range mend,
# which leaves 3s_vs_5z's zealots as they were).
#
# Cost here: a 2M run on 3s_vs_5z at d = 9 took 7,268-7,338 s of one core beside another run (the
# calibration). A process here is ended after 3 hours, so a run starts only with more than that left,
# two at a time, one a core.
#
#   smaclite-train sweep experiments/smac-sight.yaml --only d21 --order seed --workers 2 \
#       --out ~/smaclite-runs/smac-sight --results docs/results/smac-sight/runs
#   smaclite-train report docs/results/smac-sight/runs docs/results/combat-calibration/runs/3s_vs_5z \
#       --out docs/results/smac-sight --metric test/win_rate --metric test/return_mean
name: smac-sight
description: QMIX on 3s_vs_5z at d = 9, 15 and 21 against DSR over the paper's sets (Table 1's 3s_vs_5z rows)
seeds: 5
overrides: {test_interval: 100000, test_episodes: 100}
groups:
  - name: d21
    scenarios: [3s_vs_5z]
    trainers: [qmix]
    variants: [sight=21+timeout_terminal, sight=21+dsr+timeout_terminal]
    t_max: 2000000
  - name: d9  # seeds 0-2 are the calibration's records (in docs/results/smac-sight/runs): a sweep skips them
    scenarios: [3s_vs_5z]
    trainers: [qmix]
    variants: [sight=9+timeout_terminal]
    t_max: 2000000
  - name: d9-dsr
    scenarios: [3s_vs_5z]
    trainers: [qmix]
    variants: [sight=9+dsr+timeout_terminal]
    t_max: 2000000
  - name: d15
    scenarios: [3s_vs_5z]
    trainers: [qmix]
    variants: [sight=15+timeout_terminal, sight=15+dsr+timeout_terminal]
    t_max: 2000000
