# IM-Qatten: entity-attention GRU agents + attention QMIX mixer + inverse-model auxiliary loss, the
# learner the DSR paper runs on SMAC-DT (section 4.6, table C.2), as CAMA's `cama_qmix_atten` config:
# entity encoder 128, 4 attention heads, GRU 64, mixing embed 32, attention hypernetworks 128 wide with
# softmax mixing weights, inverse-model weight 0.005, RMSprop lr 5e-4, buffer 5000 episodes, batch 32,
# 8 parallel envs with 8 updates per 8 episodes, target copy every 200 episodes, epsilon 1 -> 0.05 over
# 200k steps (DSR's table; CAMA's own config anneals over 500k), greedy tests, 160 test episodes every
# 50k steps.
#
# `mixer: qatten` swaps in Yang et al.'s Qatten on the entity scheme (our adaptation: the reference code
# has none). `cama_ranking: true` is CAMA's attention-weight ranking with the global coach (message
# branch) off, as the DSR paper compared: a hard top-k on the attention logits per head, per agent and
# per timestep, k = ceil(rank_alpha x entities present), alpha 0.8, in acting and in training (online
# and target networks), and the inverse model sees the ranked features.
# Departure from the released CAMA code, deliberately: there the ranking runs only inside the coach
# branch (`mi_message: True`), so switching the coach off also switched the ranking off; here the
# ranking acts on the agent's own attention, which is what "ranking without the coach" means.
learner: im_qatten
mixer: attention_qmix
attn_embed_dim: 128
attn_n_heads: 4
hidden_dim: 64
mixing_embed_dim: 32
hypernet_embed: 128
softmax_mixing_weights: true
inverse_model_weight: 0.005
inverse_model_hidden: 64
cama_ranking: false
rank_alpha: 0.8
optimizer: rmsprop
lr: 0.0005
optim_alpha: 0.99
optim_eps: 0.00001
gamma: 0.99
batch_size: 32
buffer_size: 5000
training_iters: 8
grad_norm_clip: 10
double_q: true
target_update_interval: 200
standardise_rewards: false
epsilon_start: 1.0
epsilon_finish: 0.05
epsilon_anneal_time: 200000
evaluation_epsilon: 0.0
parallel_envs: 8
test_episodes: 160
test_parallel_envs: 8
test_interval: 50000
log_interval: 10000
save_interval: 50000
t_max: 10000000
