# QMIX (Rashid et al. 2018): monotonic hypernetwork mixer over shared GRU agents, as EPyMARL's q_learner.
# Values: the DSR paper's table C.1 (LBF, RWARE, SMAC columns).
# t_max is not given by the paper: EPyMARL's defaults (2,050,000 steps; 20,050,000 for RWARE).
learner: q_learning
mixer: qmix
agent: gru
hidden_dim: 128
obs_agent_id: true
obs_last_action: false
optimizer: adam
lr: 0.0005
gamma: 0.99
batch_size: 32
buffer_size: 5000
grad_norm_clip: 10
double_q: true
target_update_interval: 200
standardise_rewards: true
epsilon_start: 1.0
epsilon_finish: 0.05
epsilon_anneal_time: 50000
evaluation_epsilon: 0.05
mixing_embed_dim: 32
hypernet_layers: 2
hypernet_embed: 64
parallel_envs: 1
test_episodes: 100
t_max: 2050000

env_overrides:
  lbf:
    lr: 0.0003
    epsilon_anneal_time: 200000
    buffer_size: 5000
    test_interval: 50000
    save_interval: 50000
  rware:
    lr: 0.0005
    epsilon_anneal_time: 1000000
    buffer_size: 500
    test_interval: 500000
    save_interval: 500000
    log_interval: 50000
    t_max: 20050000
  combat:
    lr: 0.0005
    epsilon_anneal_time: 50000
    buffer_size: 5000
    test_interval: 100000
    save_interval: 100000
