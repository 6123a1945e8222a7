# The largest combat map the scenario bounds allow in units (64 a side) with five unit types, for the
# memory of a VecEnv at its n_envs bound: python benchmarks/bench_env.py --maps benchmarks/combat_64v64.yaml --envs 1024
name: combat_64v64
kind: combat
description: "64 marines, marauders and medivacs against 64 zealots and stalkers on a 256x256 map"
episode_limit: 100
map: {size: [256, 256], playable: [0, 0, 256, 256]}
allies: [{at: [60, 128], units: {marine: 32, medivac: 2, marauder: 30}}]
enemies: [{at: [196, 128], units: {zealot: 32, stalker: 32}}]
attack_point: [60, 128]
unit_types: [marine, medivac, marauder, zealot, stalker]
spawn_jitter: 0.5
sight_range: 9
return_scale: 20
