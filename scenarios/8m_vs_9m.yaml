# 8 marines against 9 marines (SMAC, hard)
name: 8m_vs_9m
kind: combat
description: "8 marines against 9 marines (SMAC, hard)"
episode_limit: 120
map:
  size: [32, 32]
  playable: [0, 8, 32, 24]
allies:
  - at: [9, 16]
    units: {marine: 8}
enemies:
  - at: [23, 16]
    units: {marine: 9}
attack_point: [9, 16]
unit_types: []
spawn_jitter: 0.5
sight_range: 9
return_scale: 20
