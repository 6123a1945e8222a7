# DSR's hyperparameters (section 4.5, figure "different hyperparameters in LBF"): the exploration
# constant c, the sliding window w (in episodes) and the set of ranges D, with QMIX on LBF at d = 10.
# The paper's text gives the sets; the values of c and w in its figure are not in the text, so these
# bracket the defaults (c = 2, w = 5000) and the range it recommends (c between 1 and 2.5). Its map is
# not named either: 10x10-4p-2f-coop (the map of its sight-range figures) is our reading.
#   c: 0.5, 1, 1.5, 2, 2.5, 3, 5          (w = 5000, D = {2,4,6,8,10})
#   w: 500, 1000, 2500, 5000, 10000       (c = 2,    D = {2,4,6,8,10})
#   D: {1,...,10}, {2,4,6,8,10}, {2,6,10}, {1,6,10}, {3,6,10}   (c = 2, w = 5000)
# The defaults (c = 2, w = 5000, D = {2,4,6,8,10}) are the one run `sight=10+dsr`, shared by the three.
#
#   smaclite-train sweep experiments/paper-ablation.yaml --out runs/ablation
#   smaclite-train report runs/ablation
# LBF groups set env_args.avail_actions: all, the condition the paper trained under: EPyMARL's gym wrapper
# reports every LBF action as available (the package's default, valid, passes LBF's own mask).
name: paper-ablation
description: SW-UCB's c, its window w and the range set D, in LBF (section 4.5)
seeds: 5
groups:
  - name: defaults
    scenarios: [lbf-10x10-4p-2f-coop]
    trainers: [qmix]
    variants: [sight=10, sight=10+dsr]
    t_max: 2050000
    overrides: {test_interval: 50000, test_episodes: 100, env_args.avail_actions: all}
  - name: c
    scenarios: [lbf-10x10-4p-2f-coop]
    trainers: [qmix]
    variants: [sight=10+dsr+ucb_c=0.5, sight=10+dsr+ucb_c=1, sight=10+dsr+ucb_c=1.5, sight=10+dsr+ucb_c=2.5,
               sight=10+dsr+ucb_c=3, sight=10+dsr+ucb_c=5]
    t_max: 2050000
    overrides: {test_interval: 50000, test_episodes: 100, env_args.avail_actions: all}
  - name: window
    scenarios: [lbf-10x10-4p-2f-coop]
    trainers: [qmix]
    variants: [sight=10+dsr+ucb_window=500, sight=10+dsr+ucb_window=1000, sight=10+dsr+ucb_window=2500,
               sight=10+dsr+ucb_window=10000]
    t_max: 2050000
    overrides: {test_interval: 50000, test_episodes: 100, env_args.avail_actions: all}
  - name: sets
    scenarios: [lbf-10x10-4p-2f-coop]
    trainers: [qmix]
    variants: ["dsr=1,2,3,4,5,6,7,8,9,10", "dsr=2,6,10", "dsr=1,6,10", "dsr=3,6,10"]
    t_max: 2050000
    overrides: {test_interval: 50000, test_episodes: 100, env_args.avail_actions: all}
