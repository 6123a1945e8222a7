# Shared DSR against per-type DSR on heterogeneous teams (issue 14), at a budget that runs on a 2-core
# machine: MAPPO (the fastest learner here) for 80k env steps per run, 5 seeds, on MMM2 (marines,
# marauders, a medivac), 3s5z (stalkers, zealots) and dt-MMM (dynamic teams of 3 to 5 marines,
# marauders and medivacs).
#   shared:    mappo+dsr       one SW-UCB over {3, 6, 9}, one range for the whole team
#   per type:  mappo+dsr_type  one SW-UCB per unit type of the team, each over {3, 6, 9} (factored)
# 30 runs, about 20 minutes with --workers 2. 80k steps is still more than an order of magnitude short
# of where MAPPO wins these battles (about 1.3M on 3s5z): returns, not win rates, are compared.
# The seeds are the outer loop (one group per seed), so a sweep cut short still has every setting.
# (A first version at 15k steps and 3 seeds, run while a long study held the cores, is kept in the
# git history of docs/results/per-type-dsr/.)
#
#   smaclite-train sweep experiments/per-type-dsr.yaml --workers 2 --out runs/per-type-dsr --no-report
#   smaclite-train report runs/per-type-dsr --out docs/results/per-type-dsr --metric test/return_mean
name: per-type-dsr
description: shared SW-UCB against per-type (factored) SW-UCB on heterogeneous teams, MAPPO, 80k steps
groups:
  - name: seed0
    scenarios: [3s5z, MMM2, dt-MMM]
    trainers: [mappo]
    variants: [dsr, dsr_type]
    seeds: [0]
    t_max: 80000
    overrides: {test_interval: 20000, test_episodes: 20, test_parallel_envs: 10, log_interval: 10000,
                save_interval: 80000}
  - name: seed1
    scenarios: [3s5z, MMM2, dt-MMM]
    trainers: [mappo]
    variants: [dsr, dsr_type]
    seeds: [1]
    t_max: 80000
    overrides: {test_interval: 20000, test_episodes: 20, test_parallel_envs: 10, log_interval: 10000,
                save_interval: 80000}
  - name: seed2
    scenarios: [3s5z, MMM2, dt-MMM]
    trainers: [mappo]
    variants: [dsr, dsr_type]
    seeds: [2]
    t_max: 80000
    overrides: {test_interval: 20000, test_episodes: 20, test_parallel_envs: 10, log_interval: 10000,
                save_interval: 80000}
  - name: seed3
    scenarios: [3s5z, MMM2, dt-MMM]
    trainers: [mappo]
    variants: [dsr, dsr_type]
    seeds: [3]
    t_max: 80000
    overrides: {test_interval: 20000, test_episodes: 20, test_parallel_envs: 10, log_interval: 10000,
                save_interval: 80000}
  - name: seed4
    scenarios: [3s5z, MMM2, dt-MMM]
    trainers: [mappo]
    variants: [dsr, dsr_type]
    seeds: [4]
    t_max: 80000
    overrides: {test_interval: 20000, test_episodes: 20, test_parallel_envs: 10, log_interval: 10000,
                save_interval: 80000}
