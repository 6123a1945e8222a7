# The sight range dilemma and DSR's effect at a budget that runs on a 2-core CPU (issue 10).
#
# Per task: every fixed range of the paper's set, DSR over that set (SW-UCB with the paper's c = 2 and
# w = 5000 episodes), and the fixed progressive schedule over the same set; 5 seeds per cell, the same
# budget and settings for every method of a task. Each run takes at most ~6 minutes of one core.
#
# Learner: MAPPO as trainers/mappo.yaml (the paper's table C.5) with one change, made before any
# result of the study and for every method alike: standardise_rewards: true (EPyMARL's mappo.yaml
# value). Why: at these budgets a run makes only 200-400 updates, and with the paper's soft target
# critic (tau 0.01 per update) the target is still mostly its random initialisation; its noise is
# larger than LBF's unscaled rewards (at most 1 per episode), so the n-step advantages chase it and
# some seeds never learn (seeds 1 and 2 of lbf-8x8-2p-2f-coop at d=8, 100k steps: test return 0.00
# and 0.00 unstandardised; 1.00 and 1.00 standardised; 0.90 and 1.00 with tau = 1, which points at
# the target critic as the cause). The paper's 2M-step runs make ~4,000 updates, where it catches up.
# LBF's action condition is the package's valid-action mask (avail_actions: valid, the default): with
# EPyMARL's every-action-available condition (what the paper trained under, `paper-*.yaml`) MAPPO
# learns little within 100k steps (0.0-0.15 on lbf-8x8-2p-2f-coop).
#
# Part A (LBF, 65 runs, 50 minutes with --workers 2 on this 2-core machine):
#   smaclite-train sweep experiments/cpu-dilemma.yaml --only 'lbf-*' --out runs/cpu-dilemma --workers 2
# Part B (SMAC's 3m, 25 runs of 300k steps, 25 minutes with --workers 2):
#   smaclite-train sweep experiments/cpu-dilemma.yaml --only '3m/*' --out runs/cpu-dilemma --workers 2
# Part A2 (DSR with its window scaled to the budget, decided from part A's controller statistics
# before any of these runs: the paper's w = 5000 episodes is for 2.05M steps, so w = 5000 * t_max /
# 2.05M, 250 and 500 episodes here; 10 runs, about 10 minutes):
#   smaclite-train sweep experiments/cpu-dilemma.yaml --only '*ucb_window*' --out runs/cpu-dilemma --workers 2
# Part C (the head-to-head on dynamic teams: IM-Qatten, IM-Qatten+CAMA, IM-Qatten+DSR over {3, 6, 9}
# on dt-sz, trained on teams of 3-5 and tested on 3-5 and on 6-8 as CAMA does; 15 runs of 300k steps,
# 68 minutes with --workers 2):
#   smaclite-train sweep experiments/cpu-dilemma.yaml --only 'dt-sz/*' --out runs/cpu-dilemma --workers 2
# IM-Qatten at the paper's width (entity encoder 128, hypernetworks 128, 8 updates per 8 episodes)
# trains dt-sz at about 60-90 env steps/s here, so a 300k-step run would take about an hour. Part C uses
# width 64 (attn_embed_dim, hypernet_embed), one update per 8 episodes, and epsilon annealed over
# 50k steps instead of 200k (what QMIX-style learners need at small budgets), the same for all three
# methods, chosen from pilots of IM-Qatten alone (seed 0). Rewards are not standardised (CAMA's value).
# Its report (return as the metric, part C alone, from a copy of its run folders without checkpoints):
#   smaclite-train report runs/cpu-dilemma-C --metric test/return_mean --out docs/results/cpu-dilemma/dt-sz
# Then the report of parts A, A2 and B (made before part C ran; with part C's runs in the same folder it
# also covers dt-sz, by win rate):
#   smaclite-train report runs/cpu-dilemma --out docs/results/cpu-dilemma
name: cpu-dilemma
description: fixed sight ranges, DSR and the fixed schedule with MAPPO at CPU budgets (issue 10)
seeds: 5
overrides: {standardise_rewards: true, test_episodes: 50}
groups:
  - name: lbf-8x8
    scenarios: [lbf-8x8-2p-2f-coop]
    trainers: [mappo]
    variants: [sight=2, sight=4, sight=6, sight=8, sight=8+dsr, "schedule=2,4,6,8"]
    t_max: 100000
    overrides: {test_interval: 10000, log_interval: 10000}
  - name: lbf-10x10
    scenarios: [lbf-10x10-4p-2f-coop]
    trainers: [mappo]
    variants: [sight=2, sight=4, sight=6, sight=8, sight=10, sight=10+dsr, "schedule=2,4,6,8,10"]
    t_max: 200000
    overrides: {test_interval: 20000, log_interval: 20000}
  - name: lbf-8x8-window
    scenarios: [lbf-8x8-2p-2f-coop]
    trainers: [mappo]
    variants: [sight=8+dsr+ucb_window=250]
    t_max: 100000
    overrides: {test_interval: 10000, log_interval: 10000}
  - name: lbf-10x10-window
    scenarios: [lbf-10x10-4p-2f-coop]
    trainers: [mappo]
    variants: [sight=10+dsr+ucb_window=500]
    t_max: 200000
    overrides: {test_interval: 20000, log_interval: 20000}
  - name: smac-3m
    scenarios: [3m]
    trainers: [mappo]
    variants: [sight=3, sight=6, sight=9, sight=9+dsr, "schedule=3,6,9"]
    t_max: 300000
    overrides: {test_interval: 30000, log_interval: 30000}
  - name: dt-sz
    scenarios: [dt-sz]
    trainers: [im_qatten]
    variants: [default, cama, dsr]
    t_max: 300000
    overrides: {attn_embed_dim: 64, hypernet_embed: 64, training_iters: 1, epsilon_anneal_time: 50000,
                standardise_rewards: false, test_episodes: 48, test_interval: 30000, log_interval: 30000,
                test_generalisation: true, env_args.test_sizes: [6, 7, 8]}
