"""The learners' arithmetic against the reference's: pymarlzooplus 1.1.0's own `q_learner` and
`ppo_learner` (EPyMARL's), run in their own venv (benchmarks/reference/), from the same weights on the
same batch of real episodes (random play on 3m: available-action masks, true terminals, a timeout,
zero padding). Two updates each, so that the running reward statistics and Adam's state are exercised
too: the losses, the gradient norms, every parameter's (clipped) gradient at every optimiser step and
the weights after the updates agree to 1e-5.

Without the reference venv (`python benchmarks/reference/reference.py setup`) these tests skip.
"""
from __future__ import annotations

import copy
import dataclasses
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest
import torch
from batches import real_batch

from smaclite_dsr.learners.configs import PPOConfig, QLearningConfig
from smaclite_dsr.learners.ppo import PPOLearner
from smaclite_dsr.learners.q_learning import QLearner

ROOT = Path(__file__).resolve().parent.parent
_SPEC = importlib.util.spec_from_file_location("reference", ROOT / "benchmarks" / "reference" / "reference.py")
reference = sys.modules["reference"] = importlib.util.module_from_spec(_SPEC)  # dataclasses look it up
_SPEC.loader.exec_module(reference)

PYTHON = reference.reference_python()
pytestmark = pytest.mark.skipif(PYTHON is None, reason=f"no reference venv at {reference.venv_dir()} "
                                "(python benchmarks/reference/reference.py setup)")
TOL = 1e-5
UPDATES = 2
GRU_NAMES = {"rnn.weight_ih_l0": "rnn.weight_ih", "rnn.weight_hh_l0": "rnn.weight_hh",
             "rnn.bias_ih_l0": "rnn.bias_ih", "rnn.bias_hh_l0": "rnn.bias_hh"}


def agent_weights(agent: torch.nn.Module) -> dict[str, torch.Tensor]:
    """Our GRU agent's state dict under EPyMARL's RNNAgent names (nn.GRU's *_l0 -> nn.GRUCell's)."""
    return {GRU_NAMES.get(k, k): v.clone() for k, v in agent.state_dict().items()}


def critic_weights(critic: torch.nn.Module) -> dict[str, torch.Tensor]:
    """Our critic's MLP (fc1, fc2, fc3 under `net.`) under EPyMARL's critic names."""
    return {k.removeprefix("net."): v.clone() for k, v in critic.state_dict().items()}


def pymarl_batch(batch) -> dict[str, torch.Tensor]:
    """Our EpisodeBatch -> EPyMARL's layout: every field on the T+1 stored steps, `filled` 1 on each
    episode's L+1 of them (its steps and its final one)."""
    b, t = batch.actions.shape[:2]
    pad = lambda x: torch.cat([x, torch.zeros_like(x[:, :1])], dim=1)  # noqa: E731
    return {"obs": batch.obs.clone(), "state": batch.state.clone(), "avail_actions": batch.avail.int(),
            "actions": pad(batch.actions).unsqueeze(-1), "reward": pad(batch.reward).unsqueeze(-1),
            "terminated": pad(batch.terminated).unsqueeze(-1).to(torch.uint8),
            "filled": torch.cat([torch.ones(b, 1), batch.filled], dim=1).unsqueeze(-1)}


def perturb(module: torch.nn.Module, seed: int) -> None:
    """Move a target network away from the live one, so that double Q's argmax (live) and evaluation
    (target), or the critic and its target, are told apart."""
    g = torch.Generator().manual_seed(seed)
    with torch.no_grad():
        for p in module.parameters():
            p.add_(0.05 * torch.randn(p.shape, generator=g))


def record_steps(optimiser, params: dict[str, torch.nn.Parameter], record: list) -> None:
    step = optimiser.step

    def recording_step(*a, **k):
        record.append({n: p.grad.detach().clone() for n, p in params.items()})
        return step(*a, **k)

    optimiser.step = recording_step


def run_reference(tmp_path: Path, case: dict) -> dict:
    path_in, path_out = tmp_path / "case.pt", tmp_path / "out.pt"
    torch.save(case, path_in)
    done = subprocess.run([str(PYTHON), str(ROOT / "benchmarks" / "reference" / "pymarl_side.py"), "losses",
                           str(path_in), str(path_out)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    return torch.load(path_out, weights_only=False)


def case_args(m, info: dict) -> dict:
    return {**m.algo, "n_agents": info["n_agents"], "n_actions": info["n_actions"],
            "state_shape": info["state_shape"], "obs_shape": info["obs_shape"], "use_cuda": False,
            "learner_log_interval": 1}


def assert_close(ours: dict[str, torch.Tensor], theirs: dict[str, torch.Tensor], what: str) -> None:
    assert set(ours) == set(theirs), (what, sorted(set(ours) ^ set(theirs)))
    for name in ours:
        err = (ours[name] - theirs[name]).abs().max().item()
        scale = max(1.0, theirs[name].abs().max().item())
        assert err <= TOL * scale, f"{what}: {name} differs by {err:.3g}"


def batch_3m(learner_cls, **kwargs):
    batch, info = real_batch("3m", learner_cls, n_episodes=8, episode_limit=32, seed=0, **kwargs)
    lengths = batch.filled.sum(1)
    ended = batch.terminated.sum(1) > 0
    assert bool(ended.any()) and bool((~ended).any()), "the batch needs terminal and timed-out episodes"
    assert int(lengths.min()) < int(lengths.max()), "the batch needs padding"
    return batch, info


@pytest.mark.parametrize("mixer", ["qmix", "vdn", None])
@pytest.mark.parametrize("last_action", [False, True])
def test_q_learning_matches_epymarl_q_learner(tmp_path, mixer, last_action):
    torch.manual_seed(0)
    batch, info = batch_3m(QLearner)
    cfg = dataclasses.replace(QLearningConfig(), mixer=mixer, obs_last_action=last_action, hidden_dim=32)
    ours = QLearner.from_env_info(cfg, info)
    perturb(ours.target_agent, 1)
    if ours.target_mixer is not None:
        perturb(ours.target_mixer, 2)
    weights = {"agent": agent_weights(ours.agent), "target_agent": agent_weights(ours.target_agent)}
    if ours.mixer is not None:
        weights.update(mixer=copy.deepcopy(ours.mixer.state_dict()),
                       target_mixer=copy.deepcopy(ours.target_mixer.state_dict()))
    m = reference.map_learner("q_learning", cfg)
    theirs = run_reference(tmp_path, {"kind": "q", "base": m.base, "args": case_args(m, info),
                                      "batch": pymarl_batch(batch), "weights": weights, "updates": UPDATES})

    params = {f"agent.{GRU_NAMES.get(k, k)}": p for k, p in ours.agent.named_parameters()}
    if ours.mixer is not None:
        params.update({f"mixer.{k}": p for k, p in ours.mixer.named_parameters()})
    record: list = []
    record_steps(ours.optimiser, params, record)
    stats = [ours.train(batch, episode=0) for _ in range(UPDATES)]

    for k, (mine, ref) in enumerate(zip(stats, theirs["stats"])):
        for key in ("loss", "grad_norm", "td_error_abs"):
            assert mine[key] == pytest.approx(ref[key], rel=TOL, abs=TOL), (k, key)
    assert len(record) == len(theirs["grads"]) == UPDATES
    for k in range(UPDATES):
        assert_close(record[k], theirs["grads"][k], f"gradients of update {k}")
    assert_close({n: p.detach() for n, p in params.items()}, theirs["weights"], "weights after the updates")


@pytest.mark.parametrize("critic_type", ["cv_critic", "ac_critic"])
def test_ppo_matches_epymarl_ppo_learner(tmp_path, critic_type):
    torch.manual_seed(0)
    cfg = dataclasses.replace(PPOConfig(), critic_type=critic_type, standardise_rewards=True,
                              target_update_interval_or_tau=0.01)
    batch, info = batch_3m(PPOLearner)
    # EPyMARL's n-step returns add the value of a padding step to an episode that ends by a true
    # terminal within q_nstep steps of the batch's end (`add_value_last_step`); ours does not. Check
    # the rest on a batch where that cannot happen (tests below show the one difference by itself).
    lengths, t = batch.filled.sum(1), batch.filled.shape[1]
    ended = batch.terminated.sum(1) > 0
    assert bool((lengths[ended] <= t - cfg.q_nstep).all()), "pick a batch whose terminal episodes end early"
    ours = PPOLearner.from_env_info(cfg, info)
    perturb(ours.target_critic, 3)
    weights = {"agent": agent_weights(ours.agent), "critic": critic_weights(ours.critic),
               "target_critic": critic_weights(ours.target_critic)}
    m = reference.map_learner("ppo", cfg)
    theirs = run_reference(tmp_path, {"kind": "ppo", "base": m.base, "args": case_args(m, info),
                                      "batch": pymarl_batch(batch), "weights": weights, "updates": UPDATES})

    agent = {f"agent.{GRU_NAMES.get(k, k)}": p for k, p in ours.agent.named_parameters()}
    critic = {f"critic.{k.removeprefix('net.')}": p for k, p in ours.critic.named_parameters()}
    record: list = []
    record_steps(ours.agent_optimiser, agent, record)
    record_steps(ours.critic_optimiser, critic, record)
    stats = [ours.train(batch, episode=0) for _ in range(UPDATES)]

    names = {"critic_loss": "critic_loss", "critic_grad_norm": "critic_grad_norm", "pg_loss": "pg_loss",
             "agent_grad_norm": "agent_grad_norm", "td_error_abs": "td_error_abs", "value_mean": "q_taken_mean",
             "target_mean": "target_mean", "advantage_mean": "advantage_mean", "pi_max": "pi_max"}
    for k, (mine, ref) in enumerate(zip(stats, theirs["stats"])):
        for key, ref_key in names.items():
            assert mine[key] == pytest.approx(ref[ref_key], rel=TOL, abs=TOL), (k, key)
    # per epoch: a critic step, then an actor step, in both
    assert len(record) == len(theirs["grads"]) == 2 * cfg.epochs * UPDATES
    for k, (mine, ref) in enumerate(zip(record, theirs["grads"])):
        assert_close(mine, ref, f"gradients at optimiser step {k}")
    assert_close({n: p.detach() for n, p in {**agent, **critic}.items()}, theirs["weights"],
                 "weights after the updates")
