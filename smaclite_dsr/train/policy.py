"""A run's policy: the learner (its networks), the sight controller and, for per-type sight, the agents'
groups, built the one way a run builds them, and the ranges its test episodes play at. `Run` builds a
new one as training starts; `load_policy` restores a finished (or running) run's from its checkpoint,
which is what `smaclite-train eval` plays.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import torch

from smaclite_dsr.learners.registry import LEARNERS
from smaclite_dsr.scenario import scenario_label
from smaclite_dsr.sight import AgentGroups, SightController, build_controller
from smaclite_dsr.train import checkpoint
from smaclite_dsr.train.config import TrainConfig, load_run_config
from smaclite_dsr.train.rollout import make_envs

EvalSight = float | Callable[[Any, Any], Any]
"""One d for every test episode, or (per-type sight) a function `(env, env_ids)` that sets the agents
of the episodes starting in those envs to their groups' ranges (what `run_test_episodes` takes)."""


@dataclass
class Policy:
    cfg: TrainConfig
    learner: Any
    controller: SightController
    groups: AgentGroups | None
    """Per-type sight: which group each agent is in (None: one range per env, shared by its agents)."""
    path: Path | None = None
    """The model file it was restored from (None: built new)."""
    t_env: int = 0
    """The env step of that model."""

    @classmethod
    def build(cls, cfg: TrainConfig, env: Any, device: str | torch.device, seed: int = 0) -> "Policy":
        """New parts for `env` (an env of the run's scenario, reset, so its agents' types are known);
        `seed` seeds the randomised controllers."""
        info = env.get_env_info()
        learner = LEARNERS[cfg.learner].cls.from_env_info(cfg.algo, info, device, cfg.precision)
        groups = (AgentGroups(tuple(cfg.sight.groups), env.unit_type_names, env.n_agents, scenario_label(cfg.scenario))
                  if cfg.sight.per_type else None)
        shares = groups.shares(env.agent_type_ids()) if groups else None
        controller = build_controller(cfg.sight, return_scale=float(info["return_scale"]), t_max=cfg.t_max, seed=seed,
                                      group_shares=shares)
        return cls(cfg, learner, controller, groups)

    def eval_ranges(self) -> float | dict[str, float]:
        """The controller's evaluation range (DSR: the best window mean; fixed: its range; schedule: the
        current phase's), or per-type, each group's."""
        best = self.controller.best()
        if self.groups is None:
            return float(best)
        return {g: float(d) for g, d in zip(self.groups.groups, best)}

    def eval_sight(self, d: float | None = None) -> EvalSight:
        """What test episodes play at: `d` for every agent when given, else the controller's best range
        or, per-type, a function that sets each new test episode's agents to their groups' best ranges."""
        if d is not None:
            return float(d)
        best = self.controller.best()
        if self.groups is None:
            return float(best)
        groups, fill = self.groups, self.cfg.sight.largest
        return lambda env, ids: groups.apply(env, [best] * len(ids), ids, fill)


def load_policy(run_dir: str | Path, model: str | Path | None = None, device: str | torch.device | None = None,
                cfg: TrainConfig | None = None, agent_only: bool = True) -> Policy:
    """The policy of the run in `run_dir` from `model` (default: its latest model file), on `device`
    (default: the run's). `cfg`: the run's config with evaluation settings changed (an evaluation
    epsilon); default the run's own. `agent_only` False restores the whole learner (mixer, target
    networks, reward statistics), for reading its values rather than acting. A damaged model file is
    refused (`CheckpointError`) with the name of the newest intact one before it."""
    cfg = load_run_config(run_dir) if cfg is None else cfg
    path = Path(model) if model else checkpoint.latest_model(run_dir)
    device = cfg.device if device is None else device
    if str(device).startswith("cuda") and not torch.cuda.is_available():
        raise ValueError(f"device {device}: this torch cannot use a GPU here (torch.cuda.is_available() is False); "
                         "use --device cpu")
    try:
        state = checkpoint.load_model(path, device)
    except checkpoint.CheckpointError as exc:
        match = checkpoint.MODEL_RE.search(path.name)
        older = checkpoint.newest_intact_model(run_dir, before=int(match.group(1)) if match else None)
        if older is None:
            raise checkpoint.CheckpointError(f"{exc}; no older intact model in {checkpoint.checkpoint_dir(run_dir)}"
                                             ) from None
        raise checkpoint.CheckpointError(f"{exc}; the newest intact model before it is {older[1].name} (step "
                                         f"{older[0]:,}): evaluate that one with --model {older[1]}") from None
    env = make_envs(cfg, 1, seed=0)
    try:
        env.reset(seed=0)
        policy = Policy.build(cfg, env, device)
    finally:
        env.close()
    checkpoint.check_belongs(state, path, cfg, policy.learner.state_dict(), ("agent",) if agent_only else None)
    policy.learner.load_state_dict(state["learner"], agent_only=agent_only)
    policy.controller.load_state_dict(state["controller"])
    policy.path, policy.t_env = path, int(state["t_env"])
    return policy
