"""The PPO family without any env: n-step targets and the clipped surrogate by hand, masking of
unavailable actions and of padding, what each critic sees, target updates, checkpoints."""
import dataclasses

import numpy as np
import pytest
import torch

from smaclite_dsr.learners.batch import EpisodeBatch
from smaclite_dsr.learners.ppo import (
    PPOConfig,
    PPOLearner,
    clipped_surrogate,
    masked_policy,
    nstep_returns,
    sample_actions,
)
from smaclite_dsr.nets.critics import ObservationCritic, StateCritic


def _episode(length, t_max, terminal):
    filled = torch.zeros(1, t_max)
    filled[0, :length] = 1
    terminated = torch.zeros(1, t_max)
    terminated[0, length - 1] = float(terminal)
    return filled, terminated


# ----- n-step targets ------------------------------------------------------------------------------
def test_nstep_targets_by_hand_with_a_terminal_inside_the_window():
    # one episode of 4 steps in a batch of 5 (one padding step), ended at a true terminal
    g = 0.5
    rewards = torch.tensor([[1.0, 2.0, 3.0, 4.0, 0.0]])
    values = torch.tensor([[10.0, 20.0, 30.0, 40.0, 50.0, 60.0]]).unsqueeze(-1)  # V(0..5), one agent
    filled, terminated = _episode(4, 5, terminal=True)
    y = nstep_returns(rewards, values, filled, terminated, gamma=g, n=2)[0, :, 0]
    expected = [1 + g * 2 + g ** 2 * 30,   # t=0: r0 + g r1 + g^2 V(2)
                2 + g * 3 + g ** 2 * 40,   # t=1: r1 + g r2 + g^2 V(3)
                3 + g * 4,                 # t=2: the episode ends inside the window: no bootstrap from V(4)
                4,                         # t=3: the terminal transition itself
                0]                         # t=4: padding
    assert y.tolist() == pytest.approx(expected)


def test_nstep_targets_bootstrap_through_a_timeout():
    g = 0.5
    rewards = torch.tensor([[1.0, 2.0, 3.0, 4.0, 0.0]])
    values = torch.tensor([[10.0, 20.0, 30.0, 40.0, 50.0, 60.0]]).unsqueeze(-1)
    filled, terminated = _episode(4, 5, terminal=False)  # a timeout after 4 steps: V(4) is the final obs'
    y = nstep_returns(rewards, values, filled, terminated, gamma=g, n=2)[0, :, 0]
    expected = [1 + g * 2 + g ** 2 * 30, 2 + g * 3 + g ** 2 * 40, 3 + g * 4 + g ** 2 * 50, 4 + g * 50, 0]
    assert y.tolist() == pytest.approx(expected)
    # n = 1 is the one-step target r + g V(t+1); a window longer than the episode sums to its end
    y1 = nstep_returns(rewards, values, filled, terminated, gamma=g, n=1)[0, :, 0]
    assert y1.tolist() == pytest.approx([1 + g * 20, 2 + g * 30, 3 + g * 40, 4 + g * 50, 0])
    y9 = nstep_returns(rewards, values, *_episode(4, 5, terminal=True), gamma=g, n=9)[0, :, 0]
    assert y9.tolist() == pytest.approx([1 + g * 2 + g ** 2 * 3 + g ** 3 * 4, 2 + g * 3 + g ** 2 * 4, 3 + g * 4, 4, 0])


def _reference_nstep(rewards, values, length, terminal, gamma, n):
    """A plain loop over one episode, written from the definition."""
    out = np.zeros(len(rewards))
    for t in range(length):
        m = min(n, length - t)
        y = sum(gamma ** k * rewards[t + k] for k in range(m))
        if not (t + m == length and terminal):
            y += gamma ** m * values[t + m]
        out[t] = y
    return out


def test_nstep_targets_match_a_plain_loop_on_a_random_batch_per_agent():
    rng = np.random.default_rng(0)
    t_max, n_agents = 12, 3
    lengths, terminals = [12, 7, 3, 12], [False, True, False, True]
    rewards = torch.tensor(rng.normal(size=(4, t_max)), dtype=torch.float32)
    values = torch.tensor(rng.normal(size=(4, t_max + 1, n_agents)), dtype=torch.float32)
    filled = torch.zeros(4, t_max)
    terminated = torch.zeros(4, t_max)
    for b, (n_b, term) in enumerate(zip(lengths, terminals)):
        filled[b, :n_b] = 1
        terminated[b, n_b - 1] = float(term)
        rewards[b, n_b:] = 0
    for n in (1, 5, 10):
        y = nstep_returns(rewards, values, filled, terminated, gamma=0.9, n=n)
        assert y.shape == (4, t_max, n_agents)
        for b in range(4):
            for i in range(n_agents):
                ref = _reference_nstep(rewards[b].tolist(), values[b, :, i].tolist(), lengths[b], terminals[b], 0.9, n)
                assert y[b, :, i].tolist() == pytest.approx(ref.tolist(), abs=1e-5), (n, b, i)


# ----- the clipped surrogate, the masked policy ----------------------------------------------------
def test_clipped_surrogate_by_hand():
    ratio = torch.tensor([1.5, 0.5, 0.5, 1.5, 1.1])
    adv = torch.tensor([2.0, 2.0, -1.0, -1.0, 1.0])
    out = clipped_surrogate(torch.log(ratio), torch.zeros(5), adv, eps_clip=0.2)
    # min(rho A, clip(rho, 0.8, 1.2) A)
    assert out.tolist() == pytest.approx([1.2 * 2, 0.5 * 2, 0.8 * -1, 1.5 * -1, 1.1])
    # no gradient through the clipped side: rho > 1 + eps with A > 0
    log_pi = torch.log(torch.tensor([1.5, 1.1])).requires_grad_()
    clipped_surrogate(log_pi, torch.zeros(2), torch.tensor([2.0, 1.0]), 0.2).sum().backward()
    assert log_pi.grad[0] == 0 and log_pi.grad[1] == pytest.approx(1.1)


def test_unavailable_actions_have_probability_zero_and_are_never_sampled():
    logits = torch.tensor([[5.0, 1.0, 0.0, 2.0], [0.0, 0.0, 0.0, 0.0]])
    avail = torch.tensor([[False, True, True, False], [True, False, False, True]])
    pi = masked_policy(logits, avail)
    assert pi[0, 0] == 0 and pi[0, 3] == 0 and pi[1, 1] == 0 and pi[1, 2] == 0
    assert pi[0, 1] == pytest.approx(np.e / (np.e + 1)) and pi[1].tolist() == pytest.approx([0.5, 0, 0, 0.5])
    rng = np.random.default_rng(0)
    draws = sample_actions(np.repeat(pi.numpy()[None].astype(np.float64), 20000, 0), rng)  # [20000, 2]
    assert set(draws[:, 0].tolist()) == {1, 2} and set(draws[:, 1].tolist()) == {0, 3}
    assert np.mean(draws[:, 0] == 1) == pytest.approx(np.e / (np.e + 1), abs=0.01)
    assert np.mean(draws[:, 1] == 0) == pytest.approx(0.5, abs=0.01)
    # first and last actions unavailable, one-hot policies
    probs = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    for _ in range(100):
        assert sample_actions(probs, rng).tolist() == [1, 2, 0]


# ----- the learner ---------------------------------------------------------------------------------
def _batch(rng, b=3, t_max=6, n_agents=2, obs_dim=4, n_actions=5, lengths=(6, 4, 2)):
    obs = torch.tensor(rng.normal(size=(b, t_max + 1, n_agents, obs_dim)), dtype=torch.float32)
    avail = torch.tensor(rng.random((b, t_max + 1, n_agents, n_actions)) < 0.6)
    avail[..., 0] = True  # no-op always available
    filled = torch.zeros(b, t_max)
    terminated = torch.zeros(b, t_max)
    for i, n in enumerate(lengths):
        filled[i, :n] = 1
        terminated[i, n - 1] = float(n < t_max)
        obs[i, n + 1:] = 0
        avail[i, n + 1:] = False
    actions = torch.zeros(b, t_max, n_agents, dtype=torch.long)
    for idx in np.ndindex(b, t_max, n_agents):
        ok = np.flatnonzero(avail[idx[0], idx[1], idx[2]].numpy())
        actions[idx] = int(rng.choice(ok)) if ok.size else 0
    actions *= filled.long().unsqueeze(-1)
    reward = torch.tensor(rng.random((b, t_max)), dtype=torch.float32) * filled
    return EpisodeBatch(obs=obs, state=obs.reshape(b, t_max + 1, -1).clone(), avail=avail, actions=actions,
                        reward=reward, terminated=terminated, filled=filled)


def test_critic_input_is_the_observation_for_ippo_and_the_state_for_mappo():
    n_agents, obs_dim, state_dim = 3, 4, 7
    obs = torch.arange(2 * 5 * n_agents * obs_dim, dtype=torch.float32).view(2, 5, n_agents, obs_dim)
    state = -torch.arange(2 * 5 * state_dim, dtype=torch.float32).view(2, 5, state_dim)
    ippo = PPOLearner(PPOConfig(critic_type="ac_critic"), n_agents, obs_dim, state_dim, n_actions=5)
    mappo = PPOLearner(PPOConfig(critic_type="cv_critic"), n_agents, obs_dim, state_dim, n_actions=5)
    assert isinstance(ippo.critic, ObservationCritic) and isinstance(mappo.critic, StateCritic)
    x = ippo.critic.inputs(obs, state)
    assert x.shape == (2, 5, n_agents, obs_dim + n_agents)
    for i in range(n_agents):
        assert torch.equal(x[:, :, i, :obs_dim], obs[:, :, i])
        assert x[:, :, i, obs_dim:].tolist() == [[np.eye(n_agents)[i].tolist()] * 5] * 2
    x = mappo.critic.inputs(obs, state)
    assert x.shape == (2, 5, n_agents, state_dim + n_agents)
    for i in range(n_agents):
        assert torch.equal(x[:, :, i, :state_dim], state)
        assert x[:, :, i, state_dim:].tolist() == [[np.eye(n_agents)[i].tolist()] * 5] * 2
    # and only that input moves the value
    assert torch.equal(ippo.critic(obs, state), ippo.critic(obs, state + 1))
    assert not torch.equal(ippo.critic(obs, state), ippo.critic(obs + 1, state))
    assert torch.equal(mappo.critic(obs, state), mappo.critic(obs + 1, state))
    assert not torch.equal(mappo.critic(obs, state), mappo.critic(obs, state + 1))
    assert mappo.critic(obs, state).shape == (2, 5, n_agents)


@pytest.mark.parametrize("critic_type", ["ac_critic", "cv_critic"])
def test_update_ignores_padding_and_unavailable_actions_never_gain_probability(critic_type):
    rng = np.random.default_rng(1)
    batch = _batch(rng)
    stats = {}
    for garbage in (False, True):
        torch.manual_seed(0)
        learner = PPOLearner(PPOConfig(critic_type=critic_type, hidden_dim=16), 2, 4, 8, 5)
        b = _batch(np.random.default_rng(1))
        if garbage:  # padding steps full of junk: nothing may change
            pad = b.filled == 0
            b.obs[:, :-1][pad] = 123.0
            b.state[:, :-1][pad] = -55.0
            b.reward[pad] = 9.0
            b.actions[pad] = 4
        stats[garbage] = learner.train(b, episode=3)
        pi = learner.policy(batch)
        real = (batch.filled > 0)[..., None, None]
        assert (pi[~batch.avail[:, :-1] & real] == 0).all()
        assert torch.isfinite(torch.tensor(list(stats[garbage].values()))).all()
    assert stats[True] == pytest.approx(stats[False], rel=1e-5, abs=1e-6)


def test_one_update_moves_the_policy_towards_actions_with_positive_advantage():
    torch.manual_seed(0)
    cfg = PPOConfig(critic_type="ac_critic", hidden_dim=16, epochs=4, entropy_coef=0.0, lr=0.01, gamma=0.0)
    learner = PPOLearner(cfg, n_agents=1, obs_dim=2, state_dim=2, n_actions=3)
    b, t = 8, 1
    obs = torch.zeros(b, t + 1, 1, 2)
    avail = torch.ones(b, t + 1, 1, 3, dtype=torch.bool)
    actions = torch.tensor([0, 1, 2, 0, 1, 2, 0, 1]).view(b, t, 1)
    reward = (actions[:, :, 0] == 2).float()  # only action 2 pays
    batch = EpisodeBatch(obs=obs, state=obs.reshape(b, t + 1, 2), avail=avail, actions=actions, reward=reward,
                         terminated=torch.ones(b, t), filled=torch.ones(b, t))
    before = learner.policy(batch)[0, 0, 0, 2].item()
    learner.train(batch, episode=8)
    after = learner.policy(batch)[0, 0, 0, 2].item()
    assert after > before + 0.01


def test_target_critic_hard_and_soft_updates():
    rng = np.random.default_rng(2)
    hard = PPOLearner(PPOConfig(target_update_interval_or_tau=3, hidden_dim=8, epochs=1), 2, 4, 8, 5)
    first = {k: v.clone() for k, v in hard.target_critic.state_dict().items()}
    for update in range(1, 4):
        hard.train(_batch(rng), episode=update)
        same = all(torch.equal(first[k], v) for k, v in hard.target_critic.state_dict().items())
        assert same == (update < 3)  # copied at the third update, not before
    live = hard.critic.state_dict()
    assert all(torch.equal(live[k], v) for k, v in hard.target_critic.state_dict().items())

    soft = PPOLearner(PPOConfig(target_update_interval_or_tau=0.25, hidden_dim=8, epochs=1), 2, 4, 8, 5)
    old = {k: v.clone() for k, v in soft.target_critic.state_dict().items()}
    soft.train(_batch(rng), episode=1)
    new_live = soft.critic.state_dict()
    for k, v in soft.target_critic.state_dict().items():
        assert torch.allclose(v, 0.75 * old[k] + 0.25 * new_live[k], atol=1e-6)


def test_acting_samples_available_actions_and_checkpoints_round_trip():
    learner = PPOLearner(PPOConfig(hidden_dim=8), n_agents=2, obs_dim=4, state_dim=8, n_actions=5)
    rng = np.random.default_rng(0)
    acting = learner.start_acting(3)
    avail = np.zeros((3, 2, 5), np.int8)
    avail[:, :, [1, 3]] = 1
    seen = set()
    for _ in range(30):
        a = learner.act(acting, {"obs": rng.normal(size=(3, 2, 4)).astype(np.float32)}, avail, 0, False, rng)
        assert a.shape == (3, 2) and set(a.reshape(-1).tolist()) <= {1, 3}
        seen |= set(a.reshape(-1).tolist())
    assert seen == {1, 3}  # stochastic
    learner.reset_acting(acting, [1])
    assert acting.hidden[2:4].abs().sum() == 0 and acting.hidden[0:2].abs().sum() > 0
    greedy = PPOLearner(PPOConfig(hidden_dim=8, test_greedy=True), 2, 4, 8, 5)
    obs = rng.normal(size=(3, 2, 4)).astype(np.float32)
    picks = {tuple(greedy.act(greedy.start_acting(3), {"obs": obs}, avail, 0, True, rng).reshape(-1))
             for _ in range(10)}
    assert len(picks) == 1
    learner.train(_batch(rng), episode=1)
    state = learner.state_dict()
    other = PPOLearner(PPOConfig(hidden_dim=8), n_agents=2, obs_dim=4, state_dim=8, n_actions=5)
    other.load_state_dict(state)
    assert other.updates == 1
    for k, v in learner.critic.state_dict().items():
        assert torch.equal(v, other.critic.state_dict()[k])


def test_config_check_names_bad_values():
    bad = dict(PPOConfig(critic_type="q", buffer_size=20, target_update_interval_or_tau=2.5, eps_clip=1.5).check())
    assert set(bad) == {"critic_type", "buffer_size", "target_update_interval_or_tau", "eps_clip"}
    assert PPOConfig().check() == [] and PPOConfig(target_update_interval_or_tau=200).check() == []


# ----- on the training loop: the parallel runner, DSR, every env kind, learning ---------------------
LBF = "lbf-8x8-2p-2f-coop"
QUICK = ["--set", "hidden_dim=16", "--set", "test_episodes=4", "--set", "test_parallel_envs=2",
         "--set", "log_interval=500", "--no-progress"]


def _run(tmp_path, trainer, sets=(), t_max=1000, scenario=LBF, sight=None, seed=0):
    from smaclite_dsr.sight import spec_from_cli
    from smaclite_dsr.train.config import parse_set, resolve_config
    from smaclite_dsr.train.loop import Run, resolve_sight

    cfg = resolve_config(scenario, trainer, parse_set(list(sets)), {"t_max": t_max, "seed": seed})
    if sight:
        cfg = dataclasses.replace(cfg, sight=spec_from_cli(None, sight, None, None, None, base=cfg.sight))
    return Run(resolve_sight(cfg), tmp_path / trainer, tensorboard=False)


def test_trainer_files_carry_the_paper_tables_per_env_kind():
    from smaclite_dsr.train.config import resolve_config

    for trainer, critic, lbf_target in (("ippo", "ac_critic", 200), ("mappo", "cv_critic", 0.01)):
        lbf, rware, smac = (resolve_config(s, trainer) for s in (LBF, "rware-tiny-2ag", "8m_vs_9m"))
        for cfg in (lbf, rware, smac):
            a = cfg.algo
            assert cfg.learner == "ppo" and a.critic_type == critic and cfg.runner == "parallel"
            assert cfg.parallel_envs == 10 and a.batch_size == a.buffer_size == 10 and a.hidden_dim == 64
            assert (a.epochs, a.eps_clip, a.entropy_coef, a.gamma, a.grad_norm_clip) == (4, 0.2, 0.001, 0.99, 10)
            assert a.agent == "gru" and a.obs_agent_id and not a.standardise_rewards
        assert (lbf.algo.lr, lbf.algo.q_nstep, lbf.algo.target_update_interval_or_tau) == (0.0003, 5, lbf_target)
        assert (rware.algo.lr, rware.algo.q_nstep, rware.algo.target_update_interval_or_tau) == (0.0005, 10, 0.01)
        assert lbf.test_interval == 50_000 and rware.test_interval == 500_000 and smac.test_interval == 100_000


def test_parallel_runner_learns_once_per_round_of_lockstep_episodes_each_with_its_own_range(tmp_path):
    run = _run(tmp_path, "mappo", ["hidden_dim=8", "test_episodes=2", "test_parallel_envs=2"], t_max=1,
               sight="2,4,8")
    try:
        batches, ranges = [], []
        original_train = run.learner.train

        def spy(batch, episode):
            batches.append(batch)
            return original_train(batch, episode)

        run.learner.train = spy
        chosen = []
        original_select = run.controller.select
        run.controller.select = lambda t_env=0: chosen.append(original_select(t_env)) or chosen[-1]
        updates = []
        original_update = run.controller.update
        run.controller.update = lambda d, ret: updates.append((d, ret)) or original_update(d, ret)
        ranges.append(run.sight.copy())
        for _ in range(2):
            run.cfg = dataclasses.replace(run.cfg, t_max=run.counters.t_env + 1)
            run.train(progress=False)
        # two rounds of 10 episodes: two updates, each on that round's 10 episodes, counted by their lengths
        assert len(batches) == 2 and [b.batch_size for b in batches] == [10, 10]
        lengths = [int(b.filled.sum(1).sum()) for b in batches]
        assert run.counters.t_env == sum(lengths) and run.counters.episodes == 20 and run.counters.updates == 2
        # each env's episode drew its own range: the first round spreads over the untried ranges
        assert sorted(set(ranges[0].tolist())) == [2.0, 4.0, 8.0]
        assert len(updates) == 20 and all(d in (2.0, 4.0, 8.0) for d, _ in updates)
        assert sorted(d for d, _ in updates[:10]) == sorted(ranges[0].tolist())
        # evaluation uses the controller's evaluation range
        assert run.last_test["sight/eval_range"] == run.controller.best()
    finally:
        run.close()


@pytest.mark.parametrize("scenario,extra", [("5m_vs_6m", []), (LBF, []),
                                            ("rware-tiny-2ag", ["--set", "env_args.episode_limit=25"])])
@pytest.mark.parametrize("trainer", ["ippo", "mappo"])
def test_smoke_run_on_every_env_kind_then_eval(tmp_path, capsys, trainer, scenario, extra):
    from smaclite_dsr.cli import main
    from smaclite_dsr.train.config import load_run_config
    from smaclite_dsr.train.logger import read_metrics

    args = [scenario, trainer, "--out", str(tmp_path), *QUICK, *extra, "--t-max", "600", "--set", "test_interval=300"]
    assert main(args) == 0
    run = next((tmp_path / scenario / trainer).glob("*/seed0"))
    cfg = load_run_config(run)
    assert cfg.learner == "ppo" and cfg.runner == "parallel"
    metrics = read_metrics(run)
    assert len(metrics) >= 2 and all(np.isfinite(m["test/return_mean"]) for m in metrics)
    capsys.readouterr()
    assert main(["eval", str(run), "--episodes", "2", "--json"]) == 0
    assert '"episodes": 2' in capsys.readouterr().out
    assert main(["eval", str(run), "--epsilon", "0.1"]) == 2
    assert "has no epsilon" in capsys.readouterr().err


def test_ppo_resume_continues_exactly(tmp_path, monkeypatch):
    from smaclite_dsr.cli import main
    from smaclite_dsr.train import checkpoint
    from smaclite_dsr.train.logger import read_metrics
    from smaclite_dsr.train.loop import Run

    args = [*QUICK, "--set", "test_interval=500", "--set", "save_interval=1000", "--dsr", "2,4,8",
            "--t-max", "2500"]
    assert main([LBF, "mappo", "--out", str(tmp_path / "full"), *args]) == 0
    original = Run.log_summaries

    def killed(self, *a):
        if self.counters.t_env >= 1500:
            raise KeyboardInterrupt
        return original(self, *a)

    monkeypatch.setattr(Run, "log_summaries", killed)
    assert main([LBF, "mappo", "--out", str(tmp_path / "part"), *args]) == 130
    monkeypatch.setattr(Run, "log_summaries", original)
    part = tmp_path / "part" / LBF / "mappo" / "dsr2-4-8" / "seed0"
    full = tmp_path / "full" / LBF / "mappo" / "dsr2-4-8" / "seed0"
    assert 1000 <= checkpoint.load_resume(part)["t_env"] < 1500
    assert main(["--resume", str(part), "--no-progress"]) == 0
    assert read_metrics(part) == read_metrics(full)
    a, b = (checkpoint.load_model(checkpoint.latest_model(r)) for r in (full, part))
    assert a["t_env"] == b["t_env"] >= 2500
    for key, value in a["learner"]["agent"].items():
        assert torch.equal(value, b["learner"]["agent"][key]), key


@pytest.mark.parametrize("trainer,seed,overlap", [("ippo", 1, False), ("mappo", 0, False), ("mappo", 0, True)])
def test_ippo_and_mappo_clearly_beat_a_random_policy_on_small_lbf(tmp_path, trainer, seed, overlap):
    """The shipped trainer files (paper settings) on LBF 8x8-2p-2f-coop for 30k env steps (about 20 s each).
    On this sparse task PPO at such a budget depends on the seed (some seeds have not taken off yet, a few
    collapse back to zero: measured over seeds 0-2), so the seeds are fixed; runs reproduce exactly.
    Also with the collection overlapped with the updates (`overlap_collection`, a one-update lag)."""
    from smaclite_dsr.train.evaluation import run_test_episodes

    run = _run(tmp_path, trainer, ["test_episodes=40", "test_interval=1000000", "log_interval=1000000",
                                   "save_interval=1000000", "save_buffer=false", f"overlap_collection={overlap}"],
               t_max=30_000, seed=seed)
    try:
        untrained = run_test_episodes(run.learner, run.test_env, 40, 8.0, seed=7)["return_mean"]
        run.train(progress=False)
        trained = run_test_episodes(run.learner, run.test_env, 40, 8.0, seed=7)["return_mean"]
    finally:
        run.close()
    # a uniform random policy scores 0.008 here (300 episodes); the untrained policy about the same
    assert untrained <= 0.05 and trained >= 0.1 and trained >= 4 * max(untrained, 0.01), (untrained, trained)


def test_state_critic_forward_equals_the_mlp_on_its_inputs():
    torch.manual_seed(0)
    critic = StateCritic(n_agents=4, state_dim=9, hidden_dim=16)
    obs, state = torch.randn(3, 6, 4, 2), torch.randn(3, 6, 9)
    assert torch.allclose(critic(obs, state), critic.net(critic.inputs(obs, state)), atol=1e-6)
