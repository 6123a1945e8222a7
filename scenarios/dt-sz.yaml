# REFIL's 3-8sz_symmetric family with 3 to 5 units a side (the DSR paper's SMAC-DT setting)
name: dt-sz
kind: dynamic_team
description: "dynamic teams of stalkers and zealots, 3 to 5 a side, the same composition for both sides (REFIL sz)"
episode_limit: 150
map:
  size: [32, 32]
groups:
  - {types: [stalker, zealot], size: [3, 8]}   # REFIL 3-8sz; train_sizes and test_sizes pick the team sizes
train_sizes: [3, 4, 5]
test_sizes: [3, 4, 5]      # CAMA's default tests generalisation on [6, 7, 8]
spawn: {separation: 14, jitter: 1.0}
unit_types: [stalker, zealot]
sight_range: 9
return_scale: 20
