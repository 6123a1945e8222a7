"""The package's scenarios as a BenchMARL task family, so that any BenchMARL algorithm (MAPPO, IPPO, QMIX,
VDN, IQL, MASAC, ...) trains on them through the batched TorchRL env (`envs.torchrl_env.TorchRLEnv`).
Needs the `benchmarl` extra (`pip install torch==2.13.0 -e ".[benchmarl]"`); the package itself never
imports this module. It sits with `sight_choosing_env` above `envs` and `sight`: with `dsr`, the env
chooses each episode's sight range itself by DSR's SW-UCB, as the `-dsr` gymnasium ids do.

    from benchmarl.algorithms import MappoConfig
    from benchmarl.experiment import Experiment, ExperimentConfig
    from benchmarl.models.mlp import MlpConfig
    from smaclite_dsr.adapters.benchmarl_task import SmacliteTask

    task = SmacliteTask.MAP_8M_VS_9M.get_task({"sight_range": 21, "dsr": True})
    Experiment(task=task, algorithm_config=MappoConfig.get_from_yaml(), model_config=MlpConfig.get_from_yaml(),
               critic_model_config=MlpConfig.get_from_yaml(), seed=0, config=ExperimentConfig.get_from_yaml()).run()

One member per shipped scenario (`SmacliteTask.member("8m_vs_9m")` finds it: the name upper-cased,
`-` as `_`, `MAP_` before a leading digit), and `SmacliteTask.SCENARIO` for any YAML file
(`{"scenario": "path/to/map.yaml"}`). The config is `TaskConfig`'s fields. Every env a task builds
(BenchMARL's training env and its evaluation env) shares one DSR controller, so evaluation episodes
are chosen by it and told to it, as the `-dsr` ids' are under EPyMARL (whose test episodes go through
the same env).
"""
from __future__ import annotations

import copy
import re
from dataclasses import dataclass, field, fields
from typing import Any, Callable, Dict, List, Optional

import torch
from benchmarl.environments.common import Task, TaskClass
from tensordict import TensorDictBase
from torchrl.data import Composite
from torchrl.envs import EnvBase

from smaclite_dsr.adapters.sight_choosing_env import dsr_controller
from smaclite_dsr.envs.base import shown
from smaclite_dsr.envs.factory import make_vec_env
from smaclite_dsr.envs.torchrl_env import GROUP, TorchRLEnv
from smaclite_dsr.scenario import known_scenarios, load_scenario
from smaclite_dsr.sight.base import check_ranges
from smaclite_dsr.sight.registry import DEFAULT_UCB_C, DEFAULT_UCB_WINDOW
from smaclite_dsr.sight.spec import PAPER_LARGEST, paper_set


@dataclass
class TaskConfig:
    """A task's settings (BenchMARL checks a task's YAML file against a dataclass named TaskConfig)."""

    scenario: Optional[str] = None
    """A scenario name or YAML path; the member's scenario when left out (required for SCENARIO)."""
    sight_range: Optional[float] = None
    """Every episode's d (the scenario's own when left out); with `dsr`, the set's largest range."""
    dsr: Any = False
    """True: DSR over the paper's set ending at `sight_range` (or at the kind's largest, as the `-dsr`
    ids); a list of ranges: DSR over that set; False: a fixed d."""
    ucb_c: float = DEFAULT_UCB_C
    """SW-UCB's exploration constant."""
    ucb_window: int = DEFAULT_UCB_WINDOW
    """SW-UCB's window, in episodes."""
    replace_unavailable: bool = False
    """Replace an unavailable action by the agent's lowest available one instead of refusing it (for
    random actions that ignore the mask: `off_policy_init_random_frames`)."""
    options: Dict[str, Any] = field(default_factory=dict)
    """Env options and scenario field overrides for `make_vec_env` (e.g. {"state": "global"})."""


CONFIG_KEYS = tuple(f.name for f in fields(TaskConfig))


def member_name(scenario: str) -> str:
    """The task member of a shipped scenario: `8m_vs_9m` -> `MAP_8M_VS_9M`, `lbf-8x8-2p-2f-coop` ->
    `LBF_8X8_2P_2F_COOP`."""
    name = re.sub(r"\W", "_", scenario).upper()
    return f"MAP_{name}" if name[0].isdigit() else name


class SmacliteClass(TaskClass):
    """One scenario of the package as a BenchMARL task: discrete actions with masks, one group
    ("agents"), the env's state as BenchMARL's global state."""

    def __init__(self, name: str, config: Dict[str, Any]):
        config = dict(config or {})
        unknown = sorted(set(config) - set(CONFIG_KEYS))
        if unknown:
            raise ValueError(f"task {name}: unknown config key(s) {unknown}; allowed: {list(CONFIG_KEYS)}")
        if name != "SCENARIO":
            scenario = config.setdefault("scenario", SCENARIOS[name])
        elif not config.get("scenario"):
            raise ValueError("task SCENARIO needs config['scenario']: a scenario name or a YAML path")
        scenario = config["scenario"]
        cfg = TaskConfig(**config)
        if not isinstance(cfg.dsr, (bool, list, tuple)):
            raise ValueError(f"task {name}: dsr must be true, false or a list of sight ranges, got {shown(cfg.dsr)}")
        if not isinstance(cfg.options, dict):
            raise ValueError(f"task {name}: options must be a mapping of env options, got {shown(cfg.options)}")
        self.scenario = load_scenario(scenario)  # its kind and name; options apply when envs are made
        super().__init__(name=name, config=config)
        self.task_config = cfg
        self._controller = None
        """DSR's controller, made with the first env (it needs the env's return scale) and shared."""

    def dsr_ranges(self) -> tuple[float, ...] | None:
        """The set DSR chooses from, or None for a fixed d."""
        cfg, kind = self.task_config, self.scenario.kind
        if cfg.dsr is False:
            return None
        if cfg.dsr is True:
            largest = PAPER_LARGEST[kind]
            if kind == "lbf":  # as the -dsr ids: up to the field's side
                largest = min(largest, float(max(self.scenario.field_size)))
            ranges = paper_set(kind, largest if cfg.sight_range is None else cfg.sight_range)
        else:
            ranges = cfg.dsr
        return check_ranges(ranges, f"task {self.name}: dsr", named=cfg.sight_range)

    def make_env(self, num_envs: int, seed: Optional[int], device: Any = "cpu") -> TorchRLEnv:
        """The task's TorchRL env of `num_envs` envs; with DSR built at the set's largest range (RWARE's
        observation grid is sized by it), as the `-dsr` ids are."""
        cfg = self.task_config
        ranges = self.dsr_ranges()
        d = cfg.sight_range if ranges is None else max(ranges)
        vec = make_vec_env(cfg.scenario, num_envs, sight_range=d, seed=seed, **cfg.options)
        if ranges is not None and self._controller is None:
            self._controller = dsr_controller(ranges, vec.return_scale, cfg.ucb_c, cfg.ucb_window)
        return TorchRLEnv(vec, device=device, sight_controller=self._controller,
                          replace_unavailable=cfg.replace_unavailable)

    def get_env_fun(self, num_envs: int, continuous_actions: bool, seed: Optional[int],
                    device: Any) -> Callable[[], EnvBase]:
        if continuous_actions:
            raise ValueError(f"task {self.name}: the package's envs have discrete actions only")
        return lambda: self.make_env(num_envs, seed, device)

    def supports_continuous_actions(self) -> bool:
        return False

    def supports_discrete_actions(self) -> bool:
        return True

    def has_render(self, env: EnvBase) -> bool:
        return False  # BenchMARL's video logging needs a torchvision built for this torch

    def max_steps(self, env: EnvBase) -> int:
        return env.episode_limit

    def group_map(self, env: EnvBase) -> Dict[str, List[str]]:
        return env.group_map

    def _spec(self, env: EnvBase, keep: tuple) -> Composite:
        """The env's observation spec with only `keep` (BenchMARL reads observation, mask, state and
        info from four specs, without the env's batch dimension, as for its batched VMAS tasks)."""
        spec = env.full_observation_spec_unbatched.clone()
        for key in ("info", "state", (GROUP, "observation"), (GROUP, "action_mask")):
            if key not in keep:
                del spec[key]
        if not spec[GROUP].keys():
            del spec[GROUP]
        return spec

    def observation_spec(self, env: EnvBase) -> Composite:
        return self._spec(env, ((GROUP, "observation"),))

    def action_mask_spec(self, env: EnvBase) -> Optional[Composite]:
        return self._spec(env, ((GROUP, "action_mask"),))

    def state_spec(self, env: EnvBase) -> Optional[Composite]:
        return self._spec(env, ("state",))

    def info_spec(self, env: EnvBase) -> Optional[Composite]:
        return self._spec(env, ("info",))

    def action_spec(self, env: EnvBase) -> Composite:
        return env.full_action_spec_unbatched

    @staticmethod
    def log_info(batch: TensorDictBase) -> Dict[str, float]:
        """Win rate and mean sight range of the episodes that ended in a collected batch."""
        done = batch.get(("next", "done")).squeeze(-1)
        if not done.any():
            return {}
        info = batch.get(("next", "info"))
        return {"collection/info/win_rate": info.get("battle_won")[done].to(torch.float).mean().item(),
                "collection/info/sight_range": info.get("sight_range")[done].mean().item()}

    @staticmethod
    def env_name() -> str:
        return "smaclite_dsr"


SCENARIOS = {member_name(s): s for s in known_scenarios()}
"""Task member name -> shipped scenario."""


class _SmacliteTaskBase(Task):
    @staticmethod
    def associated_class():
        return SmacliteClass

    def get_task(self, config: Optional[Dict[str, Any]] = None) -> TaskClass:
        """The task with `config` (TaskConfig's fields; every field has a default, so None is {})."""
        return SmacliteClass(name=self.name, config=copy.deepcopy(config or {}))

    @classmethod
    def member(cls, scenario: str) -> "_SmacliteTaskBase":
        """The member of a shipped scenario, by the scenario's name."""
        if member_name(scenario) not in SCENARIOS:
            raise ValueError(f"no task for scenario {scenario!r}; shipped scenarios: {sorted(known_scenarios())} "
                             "(any YAML file: SmacliteTask.SCENARIO with config['scenario'])")
        return cls[member_name(scenario)]


SmacliteTask = _SmacliteTaskBase("SmacliteTask", [*SCENARIOS, "SCENARIO"], module=__name__)
"""One BenchMARL task per shipped scenario, and SCENARIO for any YAML file."""
