# Does overlapping collection with the update (`overlap_collection`, a one-update lag) change what
# MAPPO learns? The same task, budget and seeds, run twice: synchronously (EPyMARL's parallel runner)
# and overlapped. Settings as cpu-dilemma.yaml's lbf-10x10 group at d = 10 (MAPPO, rewards
# standardised, 200k steps), decided before any run of this check.
#   smaclite-train sweep experiments/overlap-check.yaml --out runs/overlap-check/synchronous --workers 2
#   smaclite-train sweep experiments/overlap-check.yaml --out runs/overlap-check/overlapped \
#       --set overlap_collection=true --workers 1
# The report compares the two as methods of one task: copy the runs (without checkpoints) into one
# tree, <task>/<loop>/..., then
#   smaclite-train report runs/overlap-check-report --metric test/return_mean --out docs/results/overlap-check
# (runs/overlap-check-report/lbf-10x10-4p-2f-coop/{synchronous,overlapped}/seed<k>). Result: the
# overlapped runs learned less. Final test return IQM 0.40 [0.12, 0.82] against 0.81 [0.63, 0.93],
# P(overlapped > synchronous) = 0.16 [0.00, 0.48]; 64-77 s a run on both cores against 110-124 s on one.
name: overlap-check
description: MAPPO on LBF with and without collection overlapped with the update (issue 11)
seeds: 5
overrides: {standardise_rewards: true, test_episodes: 50}
groups:
  - name: lbf-10x10
    scenarios: [lbf-10x10-4p-2f-coop]
    trainers: [mappo]
    variants: [sight=10]
    t_max: 200000
    overrides: {test_interval: 20000, log_interval: 20000}
