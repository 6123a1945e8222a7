# The sight range dilemma (section 4.3, figures "combined learning curves" and "fixed schedule"):
# QMIX at every fixed range of the DSR set against DSR over that set, on one setting per environment,
# plus the fixed progressive schedule in LBF (d = 2, 4, 6, 8, 10 over five equal phases of training).
#   LBF 10x10-4p-2f-coop-6s:  fixed 2, 4, 6 and DSR {2,4,6}
#   LBF 10x10-4p-2f-coop-10s: fixed 10, DSR {2,...,10}, schedule 2,4,6,8,10 (the paper's schedule
#                             figure does not name its map; this is our reading)
#   RWARE tiny-2ag-3s:        fixed 1, 2, 3 and DSR {1,2,3}
#   SMAC 8m_vs_9m-21s:        fixed 3, 6, ..., 21 and DSR {3,...,21}
# Budgets as paper-table1.yaml (EPyMARL's; the paper gives none, and its LBF text looks at step 2M
# "and the end of training", so its LBF runs may have been longer).
#
#   smaclite-train sweep experiments/paper-sight-dilemma.yaml --out runs/sight-dilemma
#   smaclite-train report runs/sight-dilemma
# LBF groups set env_args.avail_actions: all, the condition the paper trained under: EPyMARL's gym wrapper
# reports every LBF action as available (the package's default, valid, passes LBF's own mask).
name: paper-sight-dilemma
description: fixed sight ranges against DSR and a fixed schedule (section 4.3)
seeds: 5
groups:
  - name: lbf-6s
    scenarios: [lbf-10x10-4p-2f-coop]
    trainers: [qmix]
    variants: [sight=2, sight=4, sight=6, sight=6+dsr]
    t_max: 2050000
    overrides: {test_interval: 50000, test_episodes: 100, env_args.avail_actions: all}
  - name: lbf-10s-schedule
    scenarios: [lbf-10x10-4p-2f-coop]
    trainers: [qmix]
    variants: [sight=10, sight=10+dsr, "schedule=2,4,6,8,10"]
    t_max: 2050000
    overrides: {test_interval: 50000, test_episodes: 100, env_args.avail_actions: all}
  - name: rware-3s
    scenarios: [rware-tiny-2ag]
    trainers: [qmix]
    variants: [sight=1, sight=2, sight=3, sight=3+dsr]
    t_max: 20050000
    overrides: {test_interval: 500000, test_episodes: 100}
  - name: smac-21s
    scenarios: [8m_vs_9m]
    trainers: [qmix]
    variants: [sight=3, sight=6, sight=9, sight=12, sight=15, sight=18, sight=21, sight=21+dsr]
    t_max: 2050000
    overrides: {test_interval: 100000, test_episodes: 100}
