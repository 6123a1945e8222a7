# 10 marines against 11 marines (SMAC, hard)
name: 10m_vs_11m
kind: combat
description: "10 marines against 11 marines (SMAC, hard)"
episode_limit: 150
map:
  size: [32, 32]
  playable: [0, 8, 32, 24]
allies:
  - at: [9, 16]
    units: {marine: 10}
enemies:
  - at: [23, 16]
    units: {marine: 11}
attack_point: [9, 16]
unit_types: []
spawn_jitter: 0.5
sight_range: 9
return_scale: 20
