# Shared DSR against per-type DSR on heterogeneous teams (issue 14), at a budget that runs on a shared
# 2-core machine where this sweep, at nice 10 beside a long study at nice 0, gets about 7% of a core:
# MAPPO (the fastest learner here, about 1,400 env steps per CPU-second) for 15k env steps per run,
# on MMM2 (marines, marauders, a medivac), 3s5z (stalkers, zealots) and dt-MMM (dynamic teams of 3 to 5
# marines, marauders and medivacs).
#   shared:    mappo+dsr       one SW-UCB over {3, 6, 9}, one range for the whole team
#   per type:  mappo+dsr_type  one SW-UCB per unit type of the team, each over {3, 6, 9} (factored)
# 18 runs, about 4 CPU-minutes (measured). 15k steps is two orders of magnitude short of where MAPPO wins these
# battles (about 1.3M on 3s5z): this shows the controllers at work and the first learning only.
# The seeds are the outer loop (one group per seed), so a sweep cut short still has every setting.
#
#   nice -n 10 smaclite-train sweep experiments/per-type-dsr.yaml --workers 1 --out runs/per-type-dsr --no-report
#   smaclite-train report runs/per-type-dsr --out docs/results/per-type-dsr --metric test/return_mean
name: per-type-dsr
description: shared SW-UCB against per-type (factored) SW-UCB on heterogeneous teams, MAPPO, 15k steps
groups:
  - name: seed0
    scenarios: [3s5z, MMM2, dt-MMM]
    trainers: [mappo]
    variants: [dsr, dsr_type]
    seeds: [0]
    t_max: 15000
    overrides: {test_interval: 7500, test_episodes: 10, test_parallel_envs: 10, log_interval: 5000,
                save_interval: 15000}
  - name: seed1
    scenarios: [3s5z, MMM2, dt-MMM]
    trainers: [mappo]
    variants: [dsr, dsr_type]
    seeds: [1]
    t_max: 15000
    overrides: {test_interval: 7500, test_episodes: 10, test_parallel_envs: 10, log_interval: 5000,
                save_interval: 15000}
  - name: seed2
    scenarios: [3s5z, MMM2, dt-MMM]
    trainers: [mappo]
    variants: [dsr, dsr_type]
    seeds: [2]
    t_max: 15000
    overrides: {test_interval: 7500, test_episodes: 10, test_parallel_envs: 10, log_interval: 5000,
                save_interval: 15000}
