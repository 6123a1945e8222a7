# 5 marines against 6 marines (SMAC, hard)
name: 5m_vs_6m
kind: combat
description: "5 marines against 6 marines (SMAC, hard)"
episode_limit: 70
map:
  size: [32, 32]
  playable: [0, 8, 32, 24]
allies:
  - at: [9, 16]
    units: {marine: 5}
enemies:
  - at: [23, 16]
    units: {marine: 6}
attack_point: [9, 16]
unit_types: []
spawn_jitter: 0.5
sight_range: 9
return_scale: 20
