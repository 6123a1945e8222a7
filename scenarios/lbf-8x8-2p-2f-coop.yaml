name: lbf-8x8-2p-2f-coop
kind: lbf
description: >-
  A small, easy LBF task for quick tests and demos: 2 players must load each of 2 food together on
  an 8x8 field (lbforaging's Foraging-8x8-2p-2f-coop-v3).
field_size: 8
players: 2
max_num_food: 2
force_coop: true
min_player_level: 1
max_player_level: 2
min_food_level: 1
max_food_level: null      # the sum of the three lowest player levels (the package's default)
penalty: 0.0
episode_limit: 50         # lbforaging's max_episode_steps
sight_range: 8            # default d: the whole field
return_scale: 1.0         # LBF returns lie in [0, 1] (appendix B)
