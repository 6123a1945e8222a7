# Table 1 of the DSR paper (section 4.2): QMIX without and with DSR in every setting, 5 seeds each.
# A setting is a scenario and its default sight range d ("-10s" in the paper's row names): w/o DSR is
# the fixed range d, w/ DSR is SW-UCB over the paper's set ending at d (section 4.1):
#   LBF   d=10: {2,4,6,8,10}   d=6: {2,4,6}
#   RWARE d=5:  {1,2,3,4,5}    d=3: {1,2,3}
#   SMAC  d=9:  {3,6,9}        d=15: {3,...,15}   d=21: {3,...,21}
# c = 2 and w = 5000 (the defaults). SMAC's centralised state is the concatenated observations (the
# package's default, as in the paper). Hyperparameters: trainers/qmix.yaml (the paper's table C.1).
# Budgets: the paper gives none; these are EPyMARL's (2,050,000 env steps; 20,050,000 for RWARE), with
# the paper's test intervals (LBF 50k, RWARE 500k, SMAC 100k) and 100 test episodes (appendix B).
#
#   smaclite-train sweep experiments/paper-table1.yaml --out runs/paper-table1
#   smaclite-train sweep experiments/paper-table1.yaml --only 8m_vs_9m --scale 0.01 --seeds 3
#   smaclite-train report runs/paper-table1
# LBF groups set env_args.avail_actions: all, the condition the paper trained under: EPyMARL's gym wrapper
# reports every LBF action as available (the package's default, valid, passes LBF's own mask).
name: paper-table1
description: QMIX without and with DSR on LBF, RWARE and SMAC (Table 1 of the paper)
seeds: 5
groups:
  - name: lbf
    scenarios: [lbf-10x10-4p-2f-coop, lbf-10x10-4p-2f, lbf-10x10-4p-4f-coop]
    trainers: [qmix]
    variants: [sight=10, sight=10+dsr, sight=6, sight=6+dsr]
    t_max: 2050000
    overrides: {test_interval: 50000, test_episodes: 100, env_args.avail_actions: all}
  - name: rware
    scenarios: [rware-tiny-2ag, rware-small-2ag]
    trainers: [qmix]
    variants: [sight=5, sight=5+dsr, sight=3, sight=3+dsr]
    t_max: 20050000
    overrides: {test_interval: 500000, test_episodes: 100}
  - name: smac
    scenarios: [5m_vs_6m, 8m_vs_9m, 10m_vs_11m, 3s_vs_5z, 3s5z, MMM2]
    trainers: [qmix]
    variants: [sight=9, sight=9+dsr, sight=15, sight=15+dsr, sight=21, sight=21+dsr]
    t_max: 2050000
    overrides: {test_interval: 100000, test_episodes: 100}
