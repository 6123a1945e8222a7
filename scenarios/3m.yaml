# 3m: 3 marines against 3 marines (SMAC, easy): the smallest combat map, for quick runs and tests
name: 3m
kind: combat
description: "3 marines against 3 marines (SMAC, easy)"
episode_limit: 60
map:
  size: [32, 32]
  playable: [0, 8, 32, 24]
allies:
  - at: [9, 16]
    units: {marine: 3}
enemies:
  - at: [23, 16]
    units: {marine: 3}
attack_point: [9, 16]
unit_types: []
spawn_jitter: 0.5
sight_range: 9
return_scale: 20
