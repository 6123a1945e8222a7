# Controllers for returns that rise with training against DSR and the hand schedule (issue 21).
#
# The CPU study's lbf-10x10 group (experiments/cpu-dilemma.yaml, issue 10) at the same settings, so its
# numbers compare: MAPPO as trainers/mappo.yaml with standardise_rewards: true, 50 test episodes,
# lbf-10x10-4p-2f-coop, 200k env steps, a test and log point every 20k, the set {2, 4, 6, 8, 10}.
# Methods, 5 seeds each, all in this one run of the study so every arm shares the same code:
#   sight=10+dsr+controller=progress   learning progress (Matiisen et al. 2017; sight/progress.py)
#   sight=10+dsr+controller=rising     R-ed-UCB (Metelli et al. 2022; sight/rising.py)
#   sight=10+dsr                       DSR: the paper's SW-UCB, c = 2, w = 5000
#   schedule=2,4,6,8,10                the hand schedule over equal fifths
#   sight=6                            the best fixed range of the CPU study
#
# The new controllers' constants are the package defaults (their settings dataclasses in
# sight/registry.py), chosen before any run of this study on the synthetic rising streams only (smaclite_dsr/sight/streams.py: `rising` and
# `late`, 5000 episodes, 10 selected together as MAPPO's 10 parallel envs, noise 0.1 and 0.3), never on
# this task: the smallest sum of regrets over the two streams and two noise levels, over a grid of
# K in {50, 100, 200, 400} x epsilon in {0.05, 0.1, 0.2} (progress) and epsilon in {0.1, 0.25, 0.5} x
# sigma in {0, 0.001, 0.003, 0.01, 0.03, 0.1} (rising), 3 seeds, the best few checked on 10 seeds:
# progress K = 400, epsilon = 0.1 (sum of regrets 2017 on 10 seeds; K = 200, epsilon = 0.05: 2146);
# rising epsilon = 0.5, sigma = 0.003 (1725; epsilon = 0.25, sigma = 0.01, best on 3 seeds: 1788). The
# hand schedule's is 968 there (it is right on `rising` and wrong on `late`).
#
#   smaclite-train sweep experiments/rising-controllers.yaml --workers 1 --order seed \
#       --out ~/smaclite-runs/rising-controllers --results docs/results/rising-controllers/runs
#   smaclite-train report docs/results/rising-controllers/runs --out docs/results/rising-controllers \
#       --metric test/return_mean
#
# --order seed runs seed 0 of every cell first, so a stopped study leaves equal seed counts per cell.
name: rising-controllers
description: learning progress and R-ed-UCB against DSR, the hand schedule and d = 6 (MAPPO, lbf-10x10, issue 21)
seeds: 5
overrides: {standardise_rewards: true, test_episodes: 50}
groups:
  - name: lbf-10x10
    scenarios: [lbf-10x10-4p-2f-coop]
    trainers: [mappo]
    variants: [sight=10+dsr+controller=progress, sight=10+dsr+controller=rising, sight=10+dsr,
               "schedule=2,4,6,8,10", sight=6]
    t_max: 200000
    overrides: {test_interval: 20000, log_interval: 20000}
