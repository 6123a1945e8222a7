# 3 stalkers against 5 zealots: kiting (SMAC, hard; SMAC gives no unit-type bits here)
name: 3s_vs_5z
kind: combat
description: "3 stalkers against 5 zealots: kiting (SMAC, hard; SMAC gives no unit-type bits here)"
episode_limit: 250
map:
  size: [32, 32]
  playable: [3, 3, 29, 29]
allies:
  - at: [9, 16]
    units: {stalker: 3}
enemies:
  - at: [23, 16]
    units: {zealot: 5}
attack_point: [9, 16]
unit_types: []
spawn_jitter: 0.5
sight_range: 9
return_scale: 20
