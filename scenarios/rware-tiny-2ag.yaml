name: rware-tiny-2ag
kind: rware
description: >-
  Multi-Robot Warehouse as in the paper (appendix A.2): 2 robots deliver requested shelves in the
  tiny warehouse (11x10 grid, 1 shelf row of 3 columns); +1 per delivery (rware's rware-tiny-2ag-v2).
shelf_columns: 3
shelf_rows: 1
column_height: 8
n_agents: 2
request_queue_size: 2     # = n_agents (the package's normal difficulty)
max_inactivity_steps: null
reward_type: individual   # +1 to the delivering robot; the team reward sums the robots'
episode_limit: 500        # rware's max_steps
sight_range: 5            # default d, also the range the env is built at (option max_sight_range);
                          # the paper runs d=5 (DSR set {1,2,3,4,5}) and d=3 ({1,2,3})
return_scale: 1.0
