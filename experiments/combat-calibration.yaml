# QMIX at the paper's settings on combat maps, against the paper's own QMIX column (issue 36, section 1):
# does the simulator learn like the paper's StarCraft II? The paper's QMIX at d = 9 (Table 1, test win
# rate, mean ± std over 5 seeds): 3s5z 0.854 ± 0.086, 3s_vs_5z 0.716 ± 0.143, MMM2 0.690 ± 0.122,
# 8m_vs_9m 0.452 ± 0.114, 10m_vs_11m 0.402 ± 0.220, 5m_vs_6m 0.102 ± 0.028.
#
# Settings, fixed before any study run: QMIX as trainers/qmix.yaml's SMAC column (the paper's table
# C.1: lr 5e-4, epsilon annealed over 50k steps, buffer 5000, target every 200 episodes, standardised
# rewards), SMAC's action mask, d = 9 (SMAC's sight), and EPyMARL's timeout rule (`+timeout_terminal`:
# SMAC reports no truncation with its default continuing_episode=False, so the paper's QMIX stored a
# timeout as a terminal; docs/training.md). 3 seeds a map; 100 test episodes every 25k steps on 3m
# (500k steps: QMIX solves it in StarCraft II within a few hundred thousand) and every 100k on the
# others (2M steps each).
#
# Order and budget: 3m and 3s_vs_5z first (group order), then 3s5z and 8m_vs_9m. Pilot (seeds 100 and
# 101, not study seeds; 3m, the same settings, 300k steps, a test point every 25k; 2026-12-22):
#   step (k)     25    50    75   100   125   150   175   200
#   seed 100   0.02  0.13  0.19  0.26  0.02  0.05  0.02  0.53    test win rate
#   seed 101   0.11  0.16  0.38  0.14  0.76  0.84  0.88
# Seed 100 shows the collapse the issue reported with the package's default rule (2 of 3 seeds ending
# at 0): from 125k to 175k its test episodes run to the limit with a return near 0 (59 of 60 steps),
# then it fights again. So the collapse does not come from bootstrapping through timeouts alone, and
# 3m at 500k is kept as the study's first map, its curves read for the same dips.
#
# 3s_vs_5z's decision, made before its runs: its seed 0 runs first (by --order seed) and is the pilot. If
# it ends within the paper's band (0.716 ± 0.143) or below it, seeds 1 and 2 follow and so do 3s5z and
# 8m_vs_9m (a result either way is the calibration); only a run that fails to finish would stop them.
#
#   smaclite-train sweep experiments/combat-calibration.yaml --only 3m --only 3s_vs_5z --order seed --workers 2 \
#       --out ~/smaclite-runs/combat-calibration --results docs/results/combat-calibration/runs
#   smaclite-train report docs/results/combat-calibration/runs --out docs/results/combat-calibration \
#       --metric test/win_rate --metric test/return_mean
#
# The scan-range mend (commit 7895c04: the scripted side scans the larger of 5 and its weapon range + 0.5,
# StarCraft II's rule) came after this file's frozen commit f391075. 3m and 3s_vs_5z run on f391075 (3s_vs_5z's
# enemies are zealots, which scan 5 either way); 3s5z and 8m_vs_9m run on a commit after the mend, and so
# does a repeat of 3m's three seeds, its records apart from the first ones.
#
# Cost here: a 3m run is about 15-30 minutes of one core at 300-570 env steps/s; a 2M run on 3s_vs_5z took
# 7,268 s of one core beside another run (seed 1), one on 3s5z about 4 hours (1.2M steps in 8,760 s beside
# another run), and one on 8m_vs_9m 3-8 hours. A process here is
# ended after 3 hours, so a 2M run starts first, one a core, where its folder does not survive a stop.
name: combat-calibration
description: QMIX at the paper's settings on combat maps, against the paper's QMIX column (Table 1, d = 9)
seeds: 3
groups:
  - name: 3m
    scenarios: [3m]
    trainers: [qmix]
    variants: [sight=9+timeout_terminal]
    t_max: 500000
    overrides: {test_interval: 25000, test_episodes: 100}
  - name: 3s_vs_5z
    scenarios: [3s_vs_5z]
    trainers: [qmix]
    variants: [sight=9+timeout_terminal]
    t_max: 2000000
    overrides: {test_interval: 100000, test_episodes: 100}
  - name: 3s5z
    scenarios: [3s5z]
    trainers: [qmix]
    variants: [sight=9+timeout_terminal]
    t_max: 2000000
    overrides: {test_interval: 100000, test_episodes: 100}
  - name: 8m_vs_9m
    scenarios: [8m_vs_9m]
    trainers: [qmix]
    variants: [sight=9+timeout_terminal]
    t_max: 2000000
    overrides: {test_interval: 100000, test_episodes: 100}
