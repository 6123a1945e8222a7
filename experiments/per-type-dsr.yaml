# Shared DSR against per-type DSR on heterogeneous teams (issue 14), at a budget that runs on a shared
# 2-core machine: MAPPO (the fastest learner here, about 1,000-2,000 env steps/s on one core) for 100k
# env steps per run, 3 seeds, on MMM2 (marines, marauders, a medivac), 3s5z (stalkers, zealots) and
# dt-MMM (dynamic teams of 3 to 5 marines, marauders and medivacs).
#   shared:    mappo+dsr       one SW-UCB over {3, 6, 9}, one range for the whole team
#   per type:  mappo+dsr_type  one SW-UCB per unit type of the team, each over {3, 6, 9} (factored)
# 18 runs, about 30 core-minutes. 100k steps is far short of where MAPPO wins these battles (about
# 1.3M on 3s5z), so this measures the early learning phase only (test return, not win rate).
#
#   nice -n 10 smaclite-train sweep experiments/per-type-dsr.yaml --workers 1 --out runs/per-type-dsr
#   smaclite-train report runs/per-type-dsr --out docs/results/per-type-dsr --metric test/return_mean
name: per-type-dsr
description: shared SW-UCB against per-type (factored) SW-UCB on heterogeneous teams, MAPPO, 100k steps

# The seeds are the outer loop (one group per seed), so a sweep cut short still has every setting.
groups:
  - name: seed0
    scenarios: [3s5z, MMM2, dt-MMM]
    trainers: [mappo]
    variants: [dsr, dsr_type]
    seeds: [0]
    t_max: 100000
    overrides: {test_interval: 25000, test_episodes: 20, test_parallel_envs: 10, log_interval: 10000,
                save_interval: 100000}
  - name: seed1
    scenarios: [3s5z, MMM2, dt-MMM]
    trainers: [mappo]
    variants: [dsr, dsr_type]
    seeds: [1]
    t_max: 100000
    overrides: {test_interval: 25000, test_episodes: 20, test_parallel_envs: 10, log_interval: 10000,
                save_interval: 100000}
  - name: seed2
    scenarios: [3s5z, MMM2, dt-MMM]
    trainers: [mappo]
    variants: [dsr, dsr_type]
    seeds: [2]
    t_max: 100000
    overrides: {test_interval: 25000, test_episodes: 20, test_parallel_envs: 10, log_interval: 10000,
                save_interval: 100000}
