scenario: dt-sz
trainer: im_qatten
learner: im_qatten
seed: 0
t_max: 200000
device: cpu
torch_threads: 1
precision: bfloat16
parallel_envs: 8
timeout_as_terminal: false
runner: episode
overlap_collection: false
test_interval: 20000
test_episodes: 96
test_parallel_envs: 8
test_generalisation: true
log_interval: 20000
save_interval: 20000
keep_checkpoints: 0
save_buffer: true
mixer: attention_qmix
attn_embed_dim: 64
attn_n_heads: 4
hidden_dim: 64
mixing_embed_dim: 32
hypernet_embed: 64
softmax_mixing_weights: true
inverse_model_weight: 0.005
inverse_model_hidden: 64
cama_ranking: false
rank_alpha: 0.8
lr: 0.0005
optimizer: rmsprop
optim_alpha: 0.99
optim_eps: 1.0e-05
gamma: 0.99
batch_size: 32
buffer_size: 5000
training_iters: 8
grad_norm_clip: 10.0
double_q: true
target_update_interval: 200
standardise_rewards: false
epsilon_start: 1.0
epsilon_finish: 0.05
epsilon_anneal_time: 200000
evaluation_epsilon: 0.0
skip_padding: true
env_args:
  enemy_handicap: 1
  groups:
  - types:
    - stalker
    - zealot
    size:
    - 2
    - 8
  test_sizes:
  - 5
  - 6
  train_sizes:
  - 2
  - 3
  - 4
sight:
  mode: fixed
  ranges:
  - 9.0
  ucb_c: 2.0
  ucb_window: 5000
  controller: swucb
  per_type: {}
  joint: false
  cost: none
  cost_lambda: 0.0
  cost_table: {}
