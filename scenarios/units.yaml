# The unit table: SC2 (Legacy of the Void) stats at "Faster" game speed, as liquipedia and SMAClite
# give them. Times are Faster-speed seconds and speeds are map units per Faster second; the simulator
# runs 22.4 game loops per Faster second, 8 loops per env step (SMAC's step_mul).
#
# Fields: hp, shield, armor; damage per attack x attacks per volley; bonus damage per attack against
# targets with an attribute; cooldown between volleys; range (edge to edge; melee 0.1); speed; radius;
# attributes; air (flies over ground units); hits (ground and/or air); healers: heal_rate (hp/s),
# energy, start_energy; colossus: beam_width / beam_depth; scan_range (the scripted AI's acquisition
# distance; an attacker scans at least its attack range + 0.5, as StarCraft II); cooldown_norm (SMAC's normaliser of the state's cooldown or
# energy feature, in game loops). A scenario may override any field or add new unit types under `units:`.
marine:
  hp: 45
  armor: 0
  damage: 6
  cooldown: 0.61
  range: 5
  speed: 3.15
  radius: 0.375
  attributes: [light, biological]
  hits: [ground, air]
  cooldown_norm: 15
marauder:
  hp: 125
  armor: 1
  damage: 10
  bonus: {armored: 10}
  cooldown: 1.07
  range: 6
  speed: 3.15
  radius: 0.5625
  attributes: [armored, biological]
  hits: [ground]
  cooldown_norm: 25
medivac:
  hp: 150
  armor: 1
  damage: 0
  cooldown: 0
  range: 4
  speed: 3.5
  radius: 0.75
  attributes: [armored, mechanical]
  air: true
  hits: []
  heal_rate: 12.6
  energy: 200
  start_energy: 50
  scan_range: 10
  cooldown_norm: 200
stalker:
  hp: 80
  shield: 80
  armor: 1
  damage: 13
  bonus: {armored: 5}
  cooldown: 1.34
  range: 6
  speed: 4.13
  radius: 0.625
  attributes: [armored, mechanical]
  hits: [ground, air]
  cooldown_norm: 35
zealot:
  hp: 100
  shield: 50
  armor: 1
  damage: 8
  attacks: 2
  cooldown: 0.86
  range: 0.1
  speed: 3.15
  radius: 0.5
  attributes: [light, biological]
  hits: [ground]
  cooldown_norm: 22
colossus:
  hp: 200
  shield: 150
  armor: 1
  damage: 10
  attacks: 2
  bonus: {light: 5}
  cooldown: 1.07
  range: 7
  speed: 3.15
  radius: 1.0
  attributes: [armored, mechanical, massive]
  hits: [ground]
  beam_width: 2.8
  beam_depth: 0.3
  cooldown_norm: 24
