"""`precision: bfloat16` computes the same update as float32, within what bfloat16 implies, and keeps in
float32 everything mixed precision keeps there.

Tolerances, from bfloat16's unit roundoff U = 2^-9 (an 8-bit mantissa: a rounded operand is off by at
most U of itself; the products accumulate in float32):
- a statistic of the update (a loss, a mean Q, a TD error): within 8U (1.6%) of float32's, relative, or
  8U x 0.1 absolute for values near 0: each product layer rounds both operands (2U), and the deepest
  path here has up to 4 product layers (embedding, attention or GRU, output, mixer);
- the gradient, all parameters together: within 16U (3.1%) of float32's in norm, its backward rounding
  as many operands again;
- the weights after the step: Adam divides each gradient element by its own magnitude, so an element
  whose gradient is below the rounding can take the opposite step: at most 1% of the weights may move
  more than lr/2 apart, and none more than the optimiser's steps allow (2 lr per Adam step).
A deliberately broken cast makes these tests fail (`test_a_broken_cast_is_caught`).
"""
import copy
import dataclasses

import numpy as np
import pytest
import torch
from batches import real_batch

from smaclite_dsr import make_vec_env
from smaclite_dsr.cli import main
from smaclite_dsr.learners import im_qatten, ppo, q_learning
from smaclite_dsr.learners.precision import Precision
from smaclite_dsr.learners.registry import LEARNERS
from smaclite_dsr.train import checkpoint
from smaclite_dsr.train.config import ConfigError, resolve_config
from smaclite_dsr.train.logger import read_metrics
from smaclite_dsr.train.loop import Run

U = 2.0 ** -9
STAT_REL, STAT_ABS, GRAD_REL, MOVED_APART = 8 * U, 0.8 * U, 16 * U, 0.01

CASES = {
    "qmix": ("3m", "qmix", {}),
    "qmix-padded": ("3m", "qmix", {"skip_padding": False}),
    "qmix-lbf": ("lbf-8x8-2p-2f-coop", "qmix", {}),  # no padding: nn.GRU's own path
    "vdn": ("3m", "vdn", {}),
    "iql": ("3m", "iql", {}),
    "mappo": ("3m", "mappo", {}),
    "ippo": ("3m", "ippo", {}),
    "im_qatten": ("dt-sz", "im_qatten", {}),
    "im_qatten-cama": ("dt-sz", "im_qatten", {"cama_ranking": True}),
    "im_qatten-qatten": ("dt-sz", "im_qatten", {"mixer": "qatten"}),
}


def _case(name):
    scenario, trainer, sets = CASES[name]
    run_cfg = resolve_config(scenario, trainer)
    cls = LEARNERS[run_cfg.learner].cls
    env_args = {"test_sizes": (6, 7, 8)} if scenario.startswith("dt-") else {}
    batch, info = real_batch(scenario, cls, episode_limit=60, **env_args)
    cfg = dataclasses.replace(run_cfg.algo, **sets)
    if trainer == "im_qatten":
        cfg = dataclasses.replace(cfg, attn_embed_dim=32, hypernet_embed=32)
    return cls, cfg, info, batch


def _weights(learner):
    return torch.cat([p.detach().flatten().clone() for name, m in vars(learner).items()
                      if isinstance(m, torch.nn.Module) and not name.startswith("target") for p in m.parameters()])


def _optimisers(learner):
    return [o for o in vars(learner).values() if isinstance(o, torch.optim.Optimizer)]


def _update(learner, batch):
    """The update's statistics, every optimiser step's gradients (concatenated), and the optimiser steps."""
    grads = []

    def record(opt, args, kwargs):
        grads.append(torch.cat([p.grad.flatten() for g in opt.param_groups for p in g["params"] if p.grad is not None]))

    hooks = [opt.register_step_pre_hook(record) for opt in _optimisers(learner)]
    stats = learner.train(copy.deepcopy(batch), 0)
    for hook in hooks:
        hook.remove()
    return stats, torch.cat(grads), len(grads)


def compare(cls, cfg, info, batch):
    """float32 and bfloat16 learners from the same weights, one update each on the same batch."""
    torch.manual_seed(0)
    f32, bf16 = cls.from_env_info(cfg, info, "cpu", "float32"), cls.from_env_info(cfg, info, "cpu", "bfloat16")
    for name, module in vars(f32).items():
        if isinstance(module, torch.nn.Module):
            getattr(bf16, name).load_state_dict(module.state_dict())
    w0 = _weights(f32)
    (s32, g32, steps), (s16, g16, _) = _update(f32, batch), _update(bf16, batch)
    return {"stats": (s32, s16), "grads": (g32, g16), "moves": (_weights(f32) - w0, _weights(bf16) - w0),
            "steps": steps, "lr": cfg.lr}


def assert_within_tolerances(result):
    s32, s16 = result["stats"]
    assert s32.keys() == s16.keys()
    for key in s32:
        assert s16[key] == pytest.approx(s32[key], rel=STAT_REL, abs=STAT_ABS), key
    g32, g16 = result["grads"]
    assert float((g16 - g32).norm() / g32.norm()) <= GRAD_REL
    m32, m16 = result["moves"]
    apart = (m16 - m32).abs()
    assert float((apart > result["lr"] / 2).float().mean()) <= MOVED_APART
    assert float(apart.max()) <= 2 * result["lr"] * result["steps"] * (1 + 1e-3)


@pytest.mark.parametrize("name", list(CASES))
def test_bfloat16_update_is_float32_update_within_tolerances(name):
    result = compare(*_case(name))
    assert result["stats"][0] != result["stats"][1]  # bfloat16 really ran: not bit-identical
    assert_within_tolerances(result)


LEARNER_MODULES = {q_learning.QLearner: (q_learning, "td_targets"), ppo.PPOLearner: (ppo, "critic_targets"),
                   im_qatten.ImQattenLearner: (im_qatten, "td_targets")}
"""Each learner's module (whose gradient_step it calls) and the method that makes its targets."""


def audit(cls, cfg, info, batch):
    """Run one bfloat16 update, asserting that what stays float32 is float32: the TD (or critic) targets,
    the losses handed to the gradient step, every gradient, the weights and the optimiser's state."""
    module, targets_name = next(v for k, v in LEARNER_MODULES.items() if issubclass(cls, k))
    learner = cls.from_env_info(cfg, info, "cpu", "bfloat16")
    seen = {"targets": [], "losses": [], "grads": []}
    targets_of, step = getattr(learner, targets_name), module.gradient_step

    def targets(*args, **kwargs):
        out = targets_of(*args, **kwargs)
        seen["targets"].append(out.dtype)
        return out

    def gradient_step(optimiser, loss, params, clip):
        seen["losses"].append(loss.dtype)
        out = step(optimiser, loss, params, clip)
        seen["grads"].extend(p.grad.dtype for p in params if p.grad is not None)
        return out

    setattr(learner, targets_name, targets)
    module.gradient_step = gradient_step
    try:
        learner.train(copy.deepcopy(batch), 0)
    finally:
        module.gradient_step = step
    assert seen["targets"] and set(seen["targets"]) == {torch.float32}, f"targets in {seen['targets']}"
    assert seen["losses"] and set(seen["losses"]) == {torch.float32}, f"losses in {seen['losses']}"
    assert seen["grads"] and set(seen["grads"]) == {torch.float32}, f"gradients in {set(seen['grads'])}"
    assert {p.dtype for m in vars(learner).values() if isinstance(m, torch.nn.Module) for p in m.parameters()} == \
        {torch.float32}
    for opt in _optimisers(learner):
        for state in opt.state.values():
            assert all(v.dtype == torch.float32 for k, v in state.items() if k != "step" and v.is_floating_point())


@pytest.mark.parametrize("name", ["qmix", "mappo", "im_qatten"])
def test_what_stays_float32_stays_float32(name):
    audit(*_case(name))


class TargetsInBfloat16(q_learning.QLearner):
    """A broken cast: the TD targets rounded to bfloat16."""

    def td_targets(self, *args):
        return super().td_targets(*args).to(torch.bfloat16 if self.precision.enabled else torch.float32)


class WeightsInBfloat16(q_learning.QLearner):
    """A broken cast: the weights kept in bfloat16 (rounded after every step)."""

    def train(self, batch, episode):
        stats = super().train(batch, episode)
        if self.precision.enabled:
            with torch.no_grad():
                for p in self.params:
                    p.copy_(p.bfloat16().float())
        return stats


def test_a_broken_cast_is_caught():
    _, cfg, info, batch = _case("qmix")
    audit(q_learning.QLearner, cfg, info, batch)
    with pytest.raises(AssertionError, match="targets in .*bfloat16"):
        audit(TargetsInBfloat16, cfg, info, batch)
    assert_within_tolerances(compare(q_learning.QLearner, cfg, info, batch))
    with pytest.raises(AssertionError):
        assert_within_tolerances(compare(WeightsInBfloat16, cfg, info, batch))


def test_precision_is_checked():
    with pytest.raises(ValueError, match="float32, bfloat16"):
        Precision("float16")
    with pytest.raises(ConfigError, match="precision"):
        resolve_config("3m", "qmix", {"precision": "half"})


def test_acting_in_bfloat16_picks_float32_values():
    cls, cfg, info, batch = _case("qmix")
    learner = cls.from_env_info(cfg, info, "cpu", "bfloat16")
    acting = learner.start_acting(2)
    obs = np.random.default_rng(0).standard_normal((2, info["n_agents"], info["obs_shape"])).astype(np.float32)
    avail = np.ones((2, info["n_agents"], info["n_actions"]), dtype=np.int8)
    actions = learner.act(acting, {"obs": obs}, avail, 10 ** 6, True, np.random.default_rng(0))
    assert actions.shape == (2, info["n_agents"]) and acting.hidden.dtype == torch.float32


QMIX_TINY = ["--set", "batch_size=4", "buffer_size=40", "hidden_dim=16", "hypernet_embed=16", "mixing_embed_dim=8",
             "test_episodes=4", "test_parallel_envs=2", "test_interval=300", "log_interval=150",
             "save_interval=300", "target_update_interval=5", "epsilon_anneal_time=600", "precision=bfloat16",
             "--no-progress"]


def test_a_bfloat16_run_resumes_exactly_and_its_checkpoint_is_float32(tmp_path, monkeypatch):
    args = ["3m", "qmix", "--sight", "9", "--t-max", "1200", *QMIX_TINY]
    assert main([*args, "--out", str(tmp_path / "full")]) == 0
    original = Run.log_summaries

    def stopped(self, *a):  # stops after the checkpoint at 300
        if self.counters.t_env >= 450:
            raise KeyboardInterrupt
        return original(self, *a)

    monkeypatch.setattr(Run, "log_summaries", stopped)
    assert main([*args, "--out", str(tmp_path / "part")]) == 130
    monkeypatch.setattr(Run, "log_summaries", original)
    part, full = (tmp_path / p / "3m" / "qmix" / "sight9" / "seed0" for p in ("part", "full"))
    assert main(["--resume", str(part), "--no-progress"]) == 0
    assert read_metrics(part) == read_metrics(full) and len(read_metrics(full)) >= 4
    a, b = (checkpoint.load_model(checkpoint.latest_model(r)) for r in (full, part))
    for net in ("agent", "mixer"):
        for key, value in a["learner"][net].items():
            assert value.dtype == torch.float32 and torch.equal(value, b["learner"][net][key]), key
    # eval plays it (in the run's own precision), and a float32 learner loads it as it is
    assert main(["eval", str(full), "--episodes", "2", "--envs", "2", "--json"]) == 0
    info = make_vec_env("3m", 1).get_env_info()
    run_cfg = resolve_config("3m", "qmix", {"hidden_dim": 16, "hypernet_embed": 16, "mixing_embed_dim": 8})
    learner = q_learning.QLearner.from_env_info(run_cfg.algo, info, "cpu", "float32")
    learner.load_state_dict(a["learner"])
