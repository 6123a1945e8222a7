# IPPO (de Witt et al. 2020): independent PPO learners with a shared GRU actor and a critic on each
# agent's own observation (EPyMARL's ppo_learner with ac_critic).
# Values: the DSR paper's table C.4 (LBF, RWARE columns). SMAC is not in that table, so combat maps use
# the LBF column with EPyMARL's soft target update and SMAC's test interval (as the value-based trainers).
# Runner: EPyMARL's parallel runner: 10 envs in lock-step, one update per batch of their 10 episodes.
# t_max is not given by the paper: EPyMARL's ippo.yaml (20,050,000 steps).
learner: ppo
critic_type: ac_critic
agent: gru
hidden_dim: 64
obs_agent_id: true
obs_last_action: false
lr: 0.0003
gamma: 0.99
batch_size: 10
buffer_size: 10
grad_norm_clip: 10
q_nstep: 5
epochs: 4
eps_clip: 0.2
entropy_coef: 0.001
target_update_interval_or_tau: 0.01
standardise_rewards: false
test_greedy: false
runner: parallel
parallel_envs: 10
test_episodes: 100
t_max: 20050000

env_overrides:
  lbf:
    lr: 0.0003
    q_nstep: 5
    target_update_interval_or_tau: 200
    test_interval: 50000
    save_interval: 50000
  rware:
    lr: 0.0005
    q_nstep: 10
    target_update_interval_or_tau: 0.01
    test_interval: 500000
    save_interval: 500000
    log_interval: 50000
  combat:
    lr: 0.0003
    q_nstep: 5
    target_update_interval_or_tau: 0.01
    test_interval: 100000
    save_interval: 100000
