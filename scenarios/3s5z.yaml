# 3 stalkers and 5 zealots a side (SMAC, easy)
name: 3s5z
kind: combat
description: "3 stalkers and 5 zealots a side (SMAC, easy)"
episode_limit: 150
map:
  size: [32, 32]
  playable: [0, 8, 32, 24]
allies:
  - at: [9, 16]
    units: {stalker: 3, zealot: 5}
enemies:
  - at: [23, 16]
    units: {stalker: 3, zealot: 5}
attack_point: [9, 16]
unit_types: [stalker, zealot]
spawn_jitter: 0.5
sight_range: 9
return_scale: 20
