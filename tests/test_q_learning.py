"""The Q-learning family without any env: mixers, TD targets, masking, acting, reward standardisation."""
import dataclasses

import numpy as np
import pytest
import torch

from smaclite_dsr.learners.action_selection import LinearSchedule, epsilon_greedy
from smaclite_dsr.learners.batch import EpisodeBatch
from smaclite_dsr.learners.configs import QLearningConfig
from smaclite_dsr.learners.q_learning import QLearner
from smaclite_dsr.learners.running_stats import RunningMeanStd
from smaclite_dsr.nets.agents import GRUAgent
from smaclite_dsr.nets.qmix import QMixer
from smaclite_dsr.nets.vdn import VDNMixer


def test_qmix_is_monotonic_in_every_agent_q():
    torch.manual_seed(0)
    mixer = QMixer(n_agents=5, state_dim=30, mixing_embed_dim=32, hypernet_layers=2, hypernet_embed=64)
    qs = torch.randn(16, 7, 5, requires_grad=True)
    states = torch.randn(16, 7, 30)
    q_tot = mixer(qs, states)
    assert q_tot.shape == (16, 7, 1)
    (grad,) = torch.autograd.grad(q_tot.sum(), qs)
    assert (grad >= 0).all()
    # and with one-layer hypernetworks
    mixer1 = QMixer(n_agents=5, state_dim=30, hypernet_layers=1)
    (grad1,) = torch.autograd.grad(mixer1(qs, states).sum(), qs)
    assert (grad1 >= 0).all()


def test_vdn_sums():
    qs = torch.tensor([[[1.0, 2.0, 3.5]]])
    assert VDNMixer()(qs, torch.zeros(1, 1, 4)).item() == 6.5


def test_gru_step_matches_sequence_forward():
    torch.manual_seed(0)
    agent = GRUAgent(input_dim=6, hidden_dim=16, n_actions=4)
    x = torch.randn(3, 5, 6)
    seq = agent(x)
    h = agent.initial_hidden(3)
    steps = []
    for t in range(5):
        q, h = agent.step(x[:, t], h)
        steps.append(q)
    assert torch.allclose(torch.stack(steps, 1), seq, atol=1e-5)


def _batch(n_agents=2, t=2, n_actions=3, obs_dim=4):
    b = 1
    return EpisodeBatch(
        obs=torch.zeros(b, t + 1, n_agents, obs_dim), state=torch.zeros(b, t + 1, n_agents * obs_dim),
        avail=torch.ones(b, t + 1, n_agents, n_actions, dtype=torch.bool),
        actions=torch.zeros(b, t, n_agents, dtype=torch.long), reward=torch.tensor([[1.0, 2.0]]),
        terminated=torch.zeros(b, t), filled=torch.ones(b, t))


def test_td_target_double_q_masks_unavailable_actions_and_terminals():
    cfg = QLearningConfig(mixer="vdn", gamma=0.5, double_q=True, standardise_rewards=False)
    learner = QLearner(cfg, n_agents=2, obs_dim=4, state_dim=8, n_actions=3)
    batch = _batch()
    # live Q per agent (rows: agent 0, agent 1) at t = 0, 1, 2; argmax of t=1,2 is action 2 ...
    live = torch.tensor([[[0, 0, 0], [1, 2, 9], [1, 5, 9]],
                         [[0, 0, 0], [4, 3, 9], [2, 1, 9]]], dtype=torch.float32)
    # ... but action 2 is unavailable for both agents at t = 1 and 2, so a* = argmax over actions 0, 1
    batch.avail[:, 1:, :, 2] = False
    target = torch.tensor([[[0, 0, 0], [10, 20, 99], [30, 40, 99]],
                           [[0, 0, 0], [50, 60, 99], [70, 80, 99]]], dtype=torch.float32)
    target_q = target.view(1, 2, 3, 3).permute(0, 2, 1, 3)  # [B, T+1, n, A]
    q = live.view(1, 2, 3, 3).permute(0, 2, 1, 3)  # [B, T+1, n, A]
    # a*(t=1) = (1, 0) -> target 20 + 50 = 70; a*(t=2) = (1, 0) -> 40 + 70 = 110
    # step 0 is an ordinary step; step 1 is a timeout (terminated stays 0): both bootstrap
    y = learner.td_targets(batch, q, target_q, batch.reward)
    assert y.squeeze(-1).tolist() == [[1 + 0.5 * 70, 2 + 0.5 * 110]]
    # a true terminal at step 1: no bootstrap there
    batch.terminated[0, 1] = 1.0
    y = learner.td_targets(batch, q, target_q, batch.reward)
    assert y.squeeze(-1).tolist() == [[1 + 0.5 * 70, 2.0]]
    # without double Q: max of the target network over available actions (agent 0: 20/40, agent 1: 60/80)
    learner.cfg = dataclasses.replace(cfg, double_q=False)
    batch.terminated[0, 1] = 0.0
    y = learner.td_targets(batch, q, target_q, batch.reward)
    assert y.squeeze(-1).tolist() == [[1 + 0.5 * 80, 2 + 0.5 * 120]]


def test_iql_targets_are_per_agent():
    cfg = QLearningConfig(mixer=None, gamma=1.0, standardise_rewards=False)
    learner = QLearner(cfg, n_agents=2, obs_dim=4, state_dim=8, n_actions=3)
    batch = _batch()
    target = torch.arange(2 * 3 * 3, dtype=torch.float32).view(2, 3, 3)
    target_q = target.view(1, 2, 3, 3).permute(0, 2, 1, 3)  # [B, T+1, n, A]
    q = target.view(1, 2, 3, 3).permute(0, 2, 1, 3)
    y = learner.td_targets(batch, q, target_q, batch.reward)
    assert y.shape == (1, 2, 2)
    assert y[0].tolist() == [[1 + 5, 1 + 14], [2 + 8, 2 + 17]]


def test_loss_ignores_padded_steps():
    torch.manual_seed(0)
    cfg = QLearningConfig(mixer="qmix", hidden_dim=16, standardise_rewards=False, lr=0.0)
    learner = QLearner(cfg, n_agents=2, obs_dim=4, state_dim=8, n_actions=3)
    batch = _batch(t=3)
    batch.reward = torch.tensor([[1.0, 0.0, 0.0]])
    batch.obs.normal_()
    batch.state = batch.obs.reshape(1, 4, 8).clone()
    batch.filled = torch.tensor([[1.0, 1.0, 0.0]])  # a 2-step episode padded to 3
    loss_a = learner.train(batch, episode=0)["loss"]
    batch.actions[0, 2] = 2
    batch.reward[0, 2] = 100.0
    batch.obs[0, 3] = 50.0
    batch.state[0, 3] = 50.0
    loss_b = learner.train(batch, episode=0)["loss"]
    assert loss_a == pytest.approx(loss_b, rel=1e-6)


def test_training_reduces_the_td_error_on_a_fixed_batch():
    torch.manual_seed(0)
    for mixer in ("qmix", "vdn", None):
        cfg = QLearningConfig(mixer=mixer, hidden_dim=32, lr=0.005, target_update_interval=10**9)
        learner = QLearner(cfg, n_agents=2, obs_dim=4, state_dim=8, n_actions=3)
        batch = _batch(t=2)
        batch.obs.normal_()
        batch.state = batch.obs.reshape(1, 3, 8).clone()
        first = learner.train(batch, episode=0)["td_error_abs"]
        for _ in range(150):
            last = learner.train(batch, episode=0)["td_error_abs"]
        assert last < 0.3 * first, mixer


def test_hard_target_update_every_interval():
    cfg = QLearningConfig(mixer="vdn", hidden_dim=8, target_update_interval=200)
    learner = QLearner(cfg, n_agents=2, obs_dim=4, state_dim=8, n_actions=3)
    batch = _batch()
    learner.train(batch, episode=150)
    assert not torch.equal(learner.agent.fc2.weight, learner.target_agent.fc2.weight)
    learner.train(batch, episode=200)
    assert torch.equal(learner.agent.fc2.weight, learner.target_agent.fc2.weight)
    assert learner.last_target_update_episode == 200


def test_epsilon_greedy_respects_availability():
    rng = np.random.default_rng(0)
    q = np.array([[[5.0, 1.0, 0.0, 9.0]]]).repeat(500, axis=0)  # [500 envs, 1 agent, 4 actions]
    avail = np.array([[[1, 1, 1, 0]]], dtype=np.int8).repeat(500, axis=0)
    greedy = epsilon_greedy(q, avail, 0.0, rng)
    assert (greedy == 0).all()
    explore = epsilon_greedy(q, avail, 1.0, rng)
    assert set(explore.ravel()) == {0, 1, 2}
    sched = LinearSchedule(1.0, 0.05, 1000)
    assert sched(0) == 1.0 and sched(500) == pytest.approx(0.525) and sched(1000) == sched(10**6) == 0.05


def test_act_batches_envs_and_resets_hidden_states():
    torch.manual_seed(0)
    cfg = QLearningConfig(mixer="qmix", hidden_dim=16, obs_last_action=True)
    learner = QLearner(cfg, n_agents=3, obs_dim=5, state_dim=15, n_actions=4)
    acting = learner.start_acting(n_envs=2)
    rng = np.random.default_rng(0)
    obs = np.random.default_rng(1).normal(size=(2, 3, 5)).astype(np.float32)
    avail = np.ones((2, 3, 4), dtype=np.int8)
    avail[:, :, 0] = 0
    actions = learner.act(acting, {"obs": obs}, avail, t_env=0, test_mode=False, rng=rng)
    assert actions.shape == (2, 3) and (actions != 0).all()
    assert acting.hidden.abs().sum() > 0
    learner.reset_acting(acting, [1])
    assert acting.hidden.view(2, 3, -1)[1].abs().sum() == 0 and acting.hidden.view(2, 3, -1)[0].abs().sum() > 0
    assert (acting.last_actions[1] == -1).all() and (acting.last_actions[0] >= 1).all()


def test_running_mean_std_matches_numpy():
    rms = RunningMeanStd()
    data = [torch.randn(32, 50) * 3 + 1 for _ in range(4)]
    for x in data:
        rms.update(x)
    everything = torch.cat([x.reshape(-1) for x in data]).double()
    assert float(rms.mean) == pytest.approx(float(everything.mean()), rel=1e-3)
    assert float(rms.var) == pytest.approx(float(everything.var()), rel=1e-2)


def test_learner_state_dict_round_trip():
    cfg = QLearningConfig(mixer="qmix", hidden_dim=8)
    a = QLearner(cfg, n_agents=2, obs_dim=4, state_dim=8, n_actions=3)
    a.train(_batch(), episode=0)
    b = QLearner(cfg, n_agents=2, obs_dim=4, state_dim=8, n_actions=3)
    b.load_state_dict(a.state_dict())
    for pa, pb in zip(a.params, b.params):
        assert torch.equal(pa, pb)
    assert b.reward_stats.count == a.reward_stats.count
