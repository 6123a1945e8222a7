"""The reference's side of `benchmarks/reference/`: runs inside the reference venv (pymarlzooplus,
numpy < 2), never in this package's. It imports pymarlzooplus only, not smaclite_dsr; everything it
needs comes in a file written by `reference.py` or by `tests/test_reference.py`.

    python pymarl_side.py losses CASE.pt OUT.pt    one or more updates of pymarlzooplus's own learner
                                                   (q_learner or ppo_learner) on a given batch from
                                                   given weights: losses, gradients, new weights
    python pymarl_side.py train CONFIG.json        pymarlzooplus's own training run (its run.py, sacred
                                                   and all), with the config dict `reference.py` built

CASE.pt holds `kind` ("q" or "ppo"), `args` (pymarlzooplus config keys), `batch` (pymarlzooplus's
layout: every field [B, T+1, ...], with `filled` 1 on the T+1 stored steps of each episode), the
network weights under pymarlzooplus's parameter names, and `updates` (how many train calls).
"""
from __future__ import annotations

import json
import sys
from types import SimpleNamespace

import torch as th


class _Stats:
    """pymarlzooplus's logger interface: keeps the last value of each statistic."""

    def __init__(self):
        self.values: dict[str, float] = {}

    def log_stat(self, key, value, t):
        self.values[key] = float(value)


def _capture_steps(optimiser, params: dict[str, th.nn.Parameter], record: list) -> None:
    """Wrap optimiser.step to record every parameter's (clipped) gradient just before the step."""
    step = optimiser.step

    def recording_step(*a, **k):
        record.append({name: (p.grad.detach().clone() if p.grad is not None else th.zeros_like(p))
                       for name, p in params.items()})
        return step(*a, **k)

    optimiser.step = recording_step


def _batch(case: dict, args: SimpleNamespace):
    from pymarlzooplus.components.episode_buffer import EpisodeBatch
    from pymarlzooplus.components.transforms import OneHot

    data = case["batch"]
    b, t1 = data["obs"].shape[:2]
    scheme = {
        "state": {"vshape": data["state"].shape[-1]},
        "obs": {"vshape": data["obs"].shape[-1], "group": "agents"},
        "actions": {"vshape": (1,), "group": "agents", "dtype": th.long},
        "avail_actions": {"vshape": (args.n_actions,), "group": "agents", "dtype": th.int},
        "reward": {"vshape": (1,)},
        "terminated": {"vshape": (1,), "dtype": th.uint8},
    }
    groups = {"agents": args.n_agents}
    preprocess = {"actions": ("actions_onehot", [OneHot(out_dim=args.n_actions)])}
    batch = EpisodeBatch(scheme, groups, b, t1, preprocess=preprocess, device="cpu")
    batch.update({"state": data["state"], "obs": data["obs"], "actions": data["actions"],
                  "avail_actions": data["avail_actions"], "reward": data["reward"],
                  "terminated": data["terminated"]}, bs=slice(None), ts=slice(None))
    batch.data.transition_data["filled"][:] = data["filled"].long()
    return batch, scheme, groups


def _args(base: str, overrides: dict) -> SimpleNamespace:
    """pymarlzooplus's own config layering: default.yaml < algs/<base>.yaml < the case's keys."""
    import os

    import pymarlzooplus
    import yaml

    root = os.path.join(os.path.dirname(pymarlzooplus.__file__), "config")
    config: dict = {}
    for path in (os.path.join(root, "default.yaml"), os.path.join(root, "algs", f"{base}.yaml")):
        with open(path) as f:
            config.update(yaml.safe_load(f))
    config.update(overrides)
    return SimpleNamespace(**config)


def losses(case_path: str, out_path: str) -> None:
    case = th.load(case_path, weights_only=False)
    args = _args(case["base"], case["args"])
    batch, scheme, groups = _batch(case, args)
    from pymarlzooplus.controllers.basic_controller import BasicMAC
    mac = BasicMAC(batch.scheme, groups, args)
    stats = _Stats()
    record: list = []
    if case["kind"] == "q":
        from pymarlzooplus.learners.q_learner import QLearner
        learner = QLearner(mac, batch.scheme, stats, args)
        mac.agent.load_state_dict(case["weights"]["agent"])
        learner.target_mac.agent.load_state_dict(case["weights"]["target_agent"])
        params = {f"agent.{k}": p for k, p in mac.agent.named_parameters()}
        if learner.mixer is not None:
            learner.mixer.load_state_dict(case["weights"]["mixer"])
            learner.target_mixer.load_state_dict(case["weights"]["target_mixer"])
            params.update({f"mixer.{k}": p for k, p in learner.mixer.named_parameters()})
        _capture_steps(learner.optimiser, params, record)
    elif case["kind"] == "ppo":
        from pymarlzooplus.learners.ppo_learner import PPOLearner
        learner = PPOLearner(mac, batch.scheme, stats, args)
        for m in (mac, learner.old_mac):
            m.agent.load_state_dict(case["weights"]["agent"])
        learner.critic.load_state_dict(case["weights"]["critic"])
        learner.target_critic.load_state_dict(case["weights"]["target_critic"])
        params = {f"agent.{k}": p for k, p in mac.agent.named_parameters()}
        params.update({f"critic.{k}": p for k, p in learner.critic.named_parameters()})
        _capture_steps(learner.agent_optimiser, {k: v for k, v in params.items() if k.startswith("agent.")}, record)
        _capture_steps(learner.critic_optimiser, {k: v for k, v in params.items() if k.startswith("critic.")},
                       record)
    else:
        raise ValueError(f"unknown case kind {case['kind']!r}")

    per_update = []
    for _ in range(int(case.get("updates", 1))):
        learner.log_stats_t = -10 ** 12  # log every update
        learner.train(batch, t_env=0, episode_num=0)
        per_update.append(dict(stats.values))
    weights = {name: p.detach().clone() for name, p in params.items()}
    th.save({"stats": per_update, "grads": record, "weights": weights}, out_path)


def train(config_path: str) -> None:
    """pymarlzooplus's own entry point on a config dict (written by reference.py's `run`)."""
    import os

    with open(config_path) as f:
        params = json.load(f)
    results_dir = params.pop("results_dir")
    os.chdir(results_dir)
    import pymarlzooplus.main as main
    main.get_caller_path = lambda: results_dir  # sacred's results/ folder: the run's, not beside this script
    main.pymarlzooplus(params)


if __name__ == "__main__":
    if len(sys.argv) >= 2 and sys.argv[1] == "losses" and len(sys.argv) == 4:
        losses(sys.argv[2], sys.argv[3])
    elif len(sys.argv) >= 2 and sys.argv[1] == "train" and len(sys.argv) == 3:
        train(sys.argv[2])
    else:
        sys.exit(__doc__)
