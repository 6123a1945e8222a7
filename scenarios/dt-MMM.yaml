# REFIL's 3-8MMM_symmetric family with 3 to 5 units a side (the DSR paper's SMAC-DT setting)
name: dt-MMM
kind: dynamic_team
description: "dynamic teams of marines and marauders plus 0 to 2 medivacs, 3 to 5 a side (REFIL MMM)"
episode_limit: 150
map:
  size: [32, 32]
groups:
  - {types: [marine, marauder], size: [3, 6]}   # REFIL 3-8MMM; train_sizes and test_sizes pick the team sizes
  - {types: [medivac], size: [0, 2]}
train_sizes: [3, 4, 5]
test_sizes: [3, 4, 5]
spawn: {separation: 14, jitter: 1.0}
unit_types: [marine, marauder, medivac]
sight_range: 9
return_scale: 20
