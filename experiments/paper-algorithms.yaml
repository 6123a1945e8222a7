# DSR in other MARL algorithms (section 4.4 and appendix C.3): IQL, VDN, IPPO and MAPPO (and QMIX, for
# comparison) without and with DSR on the LBF and RWARE settings of Table 1.
# Hyperparameters: trainers/<trainer>.yaml (the paper's tables C.1, C.3, C.4, C.5).
# Budgets: none given by the paper; each trainer file's t_max (EPyMARL's: 2,050,000 env steps for the
# value-based trainers, 20,050,000 for them on RWARE, 20,050,000 for IPPO and MAPPO), with the paper's
# test intervals and 100 test episodes.
#
#   smaclite-train sweep experiments/paper-algorithms.yaml --out runs/algorithms
#   smaclite-train sweep experiments/paper-algorithms.yaml --only 'lbf-10x10-4p-4f-coop/*' --out runs/algorithms
#   smaclite-train report runs/algorithms
# LBF groups set env_args.avail_actions: all, the condition the paper trained under: EPyMARL's gym wrapper
# reports every LBF action as available (the package's default, valid, passes LBF's own mask).
name: paper-algorithms
description: IQL, VDN, IPPO, MAPPO and QMIX without and with DSR on LBF and RWARE (section 4.4)
seeds: 5
groups:
  - name: lbf
    scenarios: [lbf-10x10-4p-4f-coop, lbf-10x10-4p-2f-coop, lbf-10x10-4p-2f]
    trainers: [qmix, vdn, iql, ippo, mappo]
    variants: [sight=10, sight=10+dsr, sight=6, sight=6+dsr]
    overrides: {test_interval: 50000, test_episodes: 100, env_args.avail_actions: all}
  - name: rware
    scenarios: [rware-tiny-2ag, rware-small-2ag]
    trainers: [qmix, vdn, iql, ippo, mappo]
    variants: [sight=5, sight=5+dsr, sight=3, sight=3+dsr]
    overrides: {test_interval: 500000, test_episodes: 100}
