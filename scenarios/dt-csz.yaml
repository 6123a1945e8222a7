# REFIL's 3-8csz_symmetric family with 3 to 5 units a side (the DSR paper's SMAC-DT setting)
name: dt-csz
kind: dynamic_team
description: "dynamic teams of stalkers and zealots plus 0 to 2 colossi, 3 to 5 a side (REFIL csz)"
episode_limit: 150
map:
  size: [32, 32]
groups:
  - {types: [stalker, zealot], size: [3, 6]}   # REFIL 3-8csz; train_sizes and test_sizes pick the team sizes
  - {types: [colossus], size: [0, 2]}
train_sizes: [3, 4, 5]
test_sizes: [3, 4, 5]
spawn: {separation: 14, jitter: 1.0}
unit_types: [stalker, zealot, colossus]
sight_range: 9
return_scale: 20
