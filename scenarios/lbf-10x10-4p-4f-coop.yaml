name: lbf-10x10-4p-4f-coop
kind: lbf
description: >-
  Level-Based Foraging as in the paper (appendix A.1): 4 players, 4 food on a 10x10 field; every
  food's level is the sum of the three lowest player levels, so it takes several players loading
  together (lbforaging's Foraging-10x10-4p-4f-coop-v3).
field_size: 10
players: 4
max_num_food: 4
force_coop: true
min_player_level: 1
max_player_level: 2
min_food_level: 1
max_food_level: null      # the sum of the three lowest player levels (the package's default)
penalty: 0.0
episode_limit: 50         # lbforaging's max_episode_steps
sight_range: 10           # default d; the paper runs d=10 (DSR set {2,4,6,8,10}) and d=6 ({2,4,6})
return_scale: 1.0         # LBF returns lie in [0, 1] (appendix B)
