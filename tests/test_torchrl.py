"""The TorchRL env (`envs/torchrl_env.py`) and the BenchMARL tasks (`adapters/benchmarl_task.py`): TorchRL's own spec
check on every env kind, episodes equal to `VecEnv`'s for the same seeds and actions (partial resets
included), sight ranges set per env and chosen by DSR, and BenchMARL's MAPPO and QMIX run on 3m and LBF.

They need the extras: pip install torch==2.13.0 -e ".[test,benchmarl]" && python -m pytest tests/test_torchrl.py
"""
import json

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("torchrl", reason='needs the torchrl extra: pip install torch==2.13.0 -e ".[torchrl]"')
from tensordict import TensorDict  # noqa: E402
from torchrl.envs.utils import check_env_specs  # noqa: E402

from smaclite_dsr.envs import make_vec_env  # noqa: E402
from smaclite_dsr.envs.torchrl_env import TorchRLEnv  # noqa: E402
from smaclite_dsr.sight import SlidingWindowUCB  # noqa: E402

KINDS = {"combat": "3m", "dynamic_team": "dt-sz", "lbf": "lbf-8x8-2p-2f-coop", "rware": "rware-tiny-2ag"}


@pytest.mark.parametrize("scenario", KINDS.values(), ids=KINDS.keys())
def test_check_env_specs_on_every_kind(scenario):
    env = TorchRLEnv(scenario, n_envs=3, seed=0)
    check_env_specs(env, seed=1)
    td = env.reset()
    assert td["agents", "observation"].shape == (3, env.n_agents, env.vec.obs_dim)
    assert td["agents", "action_mask"].shape == (3, env.n_agents, env.n_actions)
    assert td["state"].shape == (3, env.vec.state_dim)
    assert env.group_map == {"agents": [f"agent_{i}" for i in range(env.n_agents)]}


def _random_actions(avail: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One available action per agent, uniformly."""
    scores = rng.random(avail.shape) * (avail > 0)
    return scores.argmax(-1)


@pytest.mark.parametrize("scenario", ["3m", "lbf-8x8-2p-2f-coop"])
def test_trajectories_equal_vecenv(scenario):
    """Same seed, same actions: every step's observation, state, mask, reward and done flags are VecEnv's
    (a finished env's step shows its final observation, the partial reset the next episode's first)."""
    n, steps = 4, 130
    vec = make_vec_env(scenario, n, seed=7)
    env = TorchRLEnv(scenario, n_envs=n, seed=7)
    obs, state = vec.reset()
    td = env.reset()
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(steps):
        np.testing.assert_array_equal(td["agents", "observation"].numpy(), obs)
        np.testing.assert_array_equal(td["state"].numpy(), state)
        np.testing.assert_array_equal(td["agents", "action_mask"].numpy(), vec.get_avail_actions() > 0)
        acts = _random_actions(vec.get_avail_actions(), rng)
        td["agents", "action"] = torch.from_numpy(acts)
        rewards, terminated, infos = vec.step(acts)
        stepped, td = env.step_and_maybe_reset(td)
        nxt = stepped["next"]
        np.testing.assert_allclose(nxt["agents", "reward"].numpy(), np.repeat(rewards[:, None, None], env.n_agents, 1),
                                   rtol=1e-6)
        timeout = np.array([bool(i.get("episode_limit", False)) for i in infos]) & terminated
        np.testing.assert_array_equal(nxt["terminated"].numpy()[:, 0], terminated & ~timeout)
        np.testing.assert_array_equal(nxt["truncated"].numpy()[:, 0], timeout)
        np.testing.assert_array_equal(nxt["agents", "done"].numpy()[..., 0],
                                      np.repeat(terminated[:, None], env.n_agents, 1))
        for i in np.flatnonzero(terminated):
            np.testing.assert_array_equal(nxt["agents", "observation"][i].numpy(), infos[i]["final_obs"])
            np.testing.assert_array_equal(nxt["state"][i].numpy(), infos[i]["final_state"])
            assert bool(nxt["info", "battle_won"][i]) == bool(infos[i].get("battle_won", False))
            ended += 1
        obs, state = vec.get_obs(), vec.get_state()
    assert ended >= n  # every env ended at least one episode on average: resets were exercised


def test_set_seed_and_partial_reset_match_vecenv():
    """`set_seed(s)` restarts every env as `VecEnv.reset(seed=s)`; a reset masked to env 0 restarts it
    alone (as `reset_envs([0])`), env 1 goes on."""
    vec = make_vec_env("3m", 2, seed=0)
    env = TorchRLEnv("3m", n_envs=2, seed=0)
    env.set_seed(5)
    td = env.reset()
    obs, _ = vec.reset(seed=5)
    np.testing.assert_array_equal(td["agents", "observation"].numpy(), obs)
    rng = np.random.default_rng(1)
    for _ in range(4):
        acts = _random_actions(vec.get_avail_actions(), rng)
        vec.step(acts)
        td["agents", "action"] = torch.from_numpy(acts)
        _, td = env.step_and_maybe_reset(td)
    before = td["agents", "observation"][1].clone()
    td["_reset"] = torch.tensor([[True], [False]])  # TorchRL's partial reset: the others keep the given data
    td = env.reset(td)
    vec.reset_envs([0])
    np.testing.assert_array_equal(td["agents", "observation"].numpy(), vec.get_obs())
    np.testing.assert_array_equal(td["agents", "observation"][1].numpy(), before.numpy())


def test_sight_range_set_per_env_at_reset():
    env = TorchRLEnv("3m", n_envs=2, seed=0)
    vec = make_vec_env("3m", 2, seed=0)
    vec.reset()
    vec.set_sight_range([3.0, 9.0])
    td = env.reset(TensorDict({"sight_range": torch.tensor([3.0, 9.0])}, batch_size=[2]))
    np.testing.assert_array_equal(env.sight_range, [3.0, 9.0])
    np.testing.assert_array_equal(td["info", "sight_range"].numpy(), [3.0, 9.0])
    np.testing.assert_array_equal(td["agents", "observation"].numpy(), vec.get_obs())
    assert not np.array_equal(vec.get_obs()[0], vec.get_obs()[1])  # d = 3 hides what d = 9 shows
    with pytest.raises(ValueError, match="above this environment's maximum sight range"):
        env.reset(TensorDict({"sight_range": torch.tensor([3.0, 1e9])}, batch_size=[2]))


def test_dsr_controller_chooses_and_hears_every_episode():
    """With DSR's SW-UCB, the first episodes try each range once (least recently selected first), every
    finished episode is told to the controller with the d it played, and its info shows that d."""
    ranges = (3.0, 6.0, 9.0)
    vec = make_vec_env("3m", 3, seed=0, episode_limit=5)
    ucb = SlidingWindowUCB(ranges, return_scale=vec.return_scale)
    env = TorchRLEnv(vec, sight_controller=ucb)
    td = env.reset()
    assert sorted(env.sight_range) == list(ranges)
    rollout = env.rollout(12, break_when_any_done=False, auto_reset=False, tensordict=td)
    done = rollout["next", "done"][..., 0]
    assert int(done.sum()) == 6 and len(ucb.window) == 6  # two 5-step episodes per env in 12 steps
    assert bool(rollout["next", "truncated"][done].all())  # the limit is a truncation
    played = rollout["next", "info", "sight_range"][done].numpy()
    assert set(played) <= set(ranges)
    assert sorted(ucb.stats()) == list(ranges) and sum(c for _, c in ucb.stats().values()) == 6


def test_unavailable_actions_refused_or_replaced():
    strict, lenient = TorchRLEnv("3m", n_envs=1, seed=0), TorchRLEnv("3m", n_envs=1, seed=0, replace_unavailable=True)
    td = strict.reset()
    lenient.reset()
    avail = strict.vec.get_avail_actions()[0]
    blocked = int(np.flatnonzero(avail[0] == 0)[0])  # an attack on an enemy out of range at the start
    acts = torch.tensor([[blocked, 1, 1]])
    with pytest.raises(ValueError, match=rf"agent 0: action {blocked} .* is not available"):
        strict.step(td.set(("agents", "action"), acts))
    out = lenient.step(td.clone().set(("agents", "action"), acts))
    expected = make_vec_env("3m", 1, seed=0)
    expected.reset()
    expected.step(np.array([[int(np.flatnonzero(avail[0])[0]), 1, 1]]))  # the lowest available action
    np.testing.assert_array_equal(out["next", "agents", "observation"].numpy(), expected.get_obs())


def test_bad_arguments_are_refused():
    with pytest.raises(TypeError, match="sight_controller must have select"):
        TorchRLEnv("3m", sight_controller=object())
    with pytest.raises(ValueError, match="autoreset=True"):
        TorchRLEnv(make_vec_env("3m", 1, autoreset=False))
    with pytest.raises(TypeError, match="a VecEnv is used as built"):
        TorchRLEnv(make_vec_env("3m", 1), seed=3)
    with pytest.raises(ValueError, match="replace_unavailable must be True or False"):
        TorchRLEnv("3m", replace_unavailable="yes")


# ----- BenchMARL ---------------------------------------------------------------------------------------------
def _benchmarl():
    return pytest.importorskip("benchmarl",
                               reason='needs the benchmarl extra: pip install torch==2.13.0 -e ".[benchmarl]"')


def test_task_family_covers_every_shipped_scenario_and_checks_its_config():
    _benchmarl()
    from smaclite_dsr.adapters.benchmarl_task import SmacliteTask
    from smaclite_dsr.scenario import known_scenarios

    assert {SmacliteTask.member(s).get_task().scenario.name for s in known_scenarios()} == set(known_scenarios())
    task = SmacliteTask.MAP_8M_VS_9M.get_task({"sight_range": 15, "dsr": True})
    assert task.dsr_ranges() == (3.0, 6.0, 9.0, 12.0, 15.0)
    assert SmacliteTask.LBF_8X8_2P_2F_COOP.get_task({"dsr": True}).dsr_ranges() == (2.0, 4.0, 6.0, 8.0)
    with pytest.raises(ValueError, match=r"unknown config key\(s\) \['sight'\]"):
        SmacliteTask.MAP_3M.get_task({"sight": 9})
    with pytest.raises(ValueError, match="must be the set's largest range"):
        SmacliteTask.MAP_3M.get_task({"sight_range": 9, "dsr": [3, 6]}).dsr_ranges()
    with pytest.raises(ValueError, match="needs config\\['scenario'\\]"):
        SmacliteTask.SCENARIO.get_task()
    with pytest.raises(ValueError, match="no task for scenario 'nope'"):
        SmacliteTask.member("nope")


def _tiny_experiment(algorithm: str, member: str, task_config: dict, folder):
    _benchmarl()
    from benchmarl.algorithms import MappoConfig, QmixConfig
    from benchmarl.experiment import Experiment, ExperimentConfig
    from benchmarl.models.mlp import MlpConfig

    from smaclite_dsr.adapters.benchmarl_task import SmacliteTask

    cfg = ExperimentConfig.get_from_yaml()
    cfg.loggers, cfg.render, cfg.save_folder, cfg.checkpoint_at_end = ["csv"], False, str(folder), True
    cfg.max_n_iters, cfg.max_n_frames = 2, None
    cfg.on_policy_collected_frames_per_batch = cfg.off_policy_collected_frames_per_batch = 80
    cfg.on_policy_n_envs_per_worker = cfg.off_policy_n_envs_per_worker = 4
    cfg.on_policy_n_minibatch_iters, cfg.on_policy_minibatch_size = 1, 80
    cfg.off_policy_n_optimizer_steps, cfg.off_policy_train_batch_size = 2, 32
    cfg.off_policy_memory_size = 1000
    # random frames ignore the action mask (TorchRLEnv's docstring): only with replace_unavailable
    cfg.off_policy_init_random_frames = 80 if task_config.get("replace_unavailable") else 0
    cfg.evaluation_interval, cfg.evaluation_episodes = 160, 2
    algo = {"mappo": MappoConfig, "qmix": QmixConfig}[algorithm].get_from_yaml()
    mlp = MlpConfig.get_from_yaml()
    exp = Experiment(task=SmacliteTask[member].get_task(task_config), algorithm_config=algo, model_config=mlp,
                     critic_model_config=mlp, seed=0, config=cfg)
    exp.run()
    return exp


@pytest.mark.parametrize("algorithm", ["mappo", "qmix"])
@pytest.mark.parametrize("member,task_config", [("MAP_3M", {"dsr": True, "replace_unavailable": True}),
                                                ("LBF_8X8_2P_2F_COOP", {"sight_range": 4})],
                         ids=["3m-dsr", "lbf"])
def test_benchmarl_experiment_runs_and_writes_its_outputs(algorithm, member, task_config, tmp_path):
    exp = _tiny_experiment(algorithm, member, task_config, tmp_path)
    assert exp.n_iters_performed == 2 and exp.total_frames == 160
    folder = exp.folder_name
    scalars = folder / folder.name / "scalars"
    frames = np.loadtxt(scalars / "counters_total_frames.csv", delimiter=",")
    np.testing.assert_array_equal(frames[:, 1], [80, 160])
    assert (scalars / "eval_reward_episode_reward_mean.csv").is_file()
    assert list((folder / "checkpoints").glob("checkpoint_160.pt"))
    record = json.loads(next(folder.glob("*.json")).read_text())
    assert "smaclite_dsr" in record  # BenchMARL's results file names the environment
    if task_config.get("dsr"):
        d = np.loadtxt(scalars / "collection_info_sight_range.csv", delimiter=",", ndmin=2)[:, 1]
        assert np.all((d >= 3) & (d <= 21))  # the mean d of a batch's episodes, chosen from {3, ..., 21}


def test_the_docs_examples_run(tmp_path, monkeypatch):
    """docs/environments.md's TorchRL and BenchMARL examples, as printed."""
    _benchmarl()
    from test_readme import DOCS, code_block

    namespace: dict = {}
    exec(compile(code_block(DOCS / "environments.md", "**The env**, for TorchRL users"), "docs env example", "exec"),
         namespace)
    assert namespace["rollout"].batch_size == (32, 150)
    np.testing.assert_array_equal(namespace["env"].sight_range, [3.0] * 16 + [21.0] * 16)
    monkeypatch.chdir(tmp_path)
    exec(compile(code_block(DOCS / "environments.md", "## TorchRL and BenchMARL"), "docs BenchMARL example", "exec"),
         namespace)
    experiment = namespace["experiment"]
    assert experiment.n_iters_performed == 3 and experiment.folder_name.parent == tmp_path
    assert list(experiment.folder_name.glob("*.json"))
    assert (experiment.folder_name / "checkpoints" / "checkpoint_1200.pt").is_file()  # as the comment says
