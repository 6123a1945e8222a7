# marines, marauders and a medivac against a larger such team (SMAC, super hard)
name: MMM2
kind: combat
description: "marines, marauders and a medivac against a larger such team (SMAC, super hard)"
episode_limit: 180
map:
  size: [32, 32]
  playable: [0, 8, 32, 24]
allies:
  - at: [9, 16]
    units: {marauder: 2, marine: 7, medivac: 1}
enemies:
  - at: [23, 16]
    units: {marauder: 3, marine: 8, medivac: 1}
attack_point: [9, 16]
unit_types: [marauder, marine, medivac]
spawn_jitter: 0.5
sight_range: 9
return_scale: 20
