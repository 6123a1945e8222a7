"""A run's configuration: typed, layered once, validated, then frozen.

Layers, each over the one before (STYLE.md, habit 2):

    1. the dataclass defaults below (and the learner's hyperparameter dataclass)
    2. the trainer file `trainers/<trainer>.yaml`
    3. that file's `env_overrides.<kind>` for the scenario's kind (combat, lbf, rware)
    4. the command line: `--set key=value` (dotted keys reach `sight.*` and `env_args.*`), then the
       dedicated flags (--seed, --t-max, --device, --sight/--dsr/--schedule, --ucb-c, --ucb-window)

Keys are flat, with EPyMARL's names (`batch_size`, `buffer_size`, `target_update_interval`, ...),
except the `sight` and `env_args` mappings. Unknown keys are errors that name the key and the file.
The resolved config is written to the run folder as `config.yaml`; `--resume` reads it back as is.
"""
from __future__ import annotations

import ast
import dataclasses
import functools
import inspect
import os
import textwrap
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

from smaclite_dsr.learners.configs import PRECISIONS
from smaclite_dsr.learners.registry import LEARNERS
from smaclite_dsr.output_paths import under
from smaclite_dsr.paths import trainer_path
from smaclite_dsr.scenario import load_scenario, scenario_label
from smaclite_dsr.sight import CONTROLLERS, SightSpec
from smaclite_dsr.train import files
from smaclite_dsr.validate import _REQUIRED, ConfigError, Fields, load_yaml, parse_yaml

ENV_KINDS = ("combat", "dynamic_team", "lbf", "rware")
"""Keys allowed under a trainer file's `env_overrides`."""
MAX_SEED = 2 ** 64 - 1
"""The largest run seed (torch.manual_seed takes unsigned 64-bit integers)."""
MAX_T_MAX = 10 ** 12
"""The largest training budget in env steps: about 4 months at 100,000 env steps/s, above this package's
fastest measured simulation (a larger one is a typo, e.g. 1e30, not a budget)."""
RUNNERS = ("episode", "parallel")
"""How the training envs' episodes are scheduled (`runner`)."""


@dataclass(frozen=True)
class TrainConfig:
    scenario: str
    """Scenario name (a file of scenarios/) or YAML path."""
    trainer: str
    """Trainer name (a file of trainers/)."""
    learner: str = "q_learning"
    """Learner family: q_learning (IQL, VDN, QMIX), im_qatten (IM-Qatten) or ppo (IPPO, MAPPO)."""
    seed: int = 0
    """Seed of the run: networks, exploration, buffer sampling, env episodes."""
    t_max: int = 2_050_000
    """Training env steps (summed over parallel envs)."""
    device: str = "cpu"
    """Torch device: cpu or cuda."""
    torch_threads: int = 1
    """torch.set_num_threads for the run."""
    precision: str = "float32"
    """The networks' matrix products: float32, or bfloat16 (mixed precision: weights, gradients, optimiser
    state, TD targets, losses and reward statistics stay float32; docs/training.md#precision)."""
    parallel_envs: int = 1
    """Training envs stepped together (EPyMARL's batch_size_run); one learner update per this many episodes."""
    timeout_as_terminal: bool = False
    """Store an episode cut by its time limit as a terminal (no bootstrap), as EPyMARL does (its gym
    wrappers never report a truncation); false bootstraps through timeouts, the correct treatment."""
    runner: str = "episode"
    """episode: an env restarts as soon as its episode ends; parallel: EPyMARL's parallel runner, the
    parallel_envs episodes start together and run in lock-step until all have ended (on-policy PPO)."""
    overlap_collection: bool = False
    """Parallel runner only: play the next round of episodes in a second process while the learner
    updates on the last one, so one run uses two cores; each round is then played by the policy from
    one update earlier (a one-update lag the synchronous loop, EPyMARL's, does not have)."""
    test_interval: int = 50_000
    """Env steps between test points (paper: LBF 50k, RWARE 500k, SMAC 100k)."""
    test_episodes: int = 100
    """Episodes per test point (EPyMARL's test_nepisode)."""
    test_parallel_envs: int = 10
    """Envs stepped together for test episodes (for speed; episode seeds derive from the run seed)."""
    test_generalisation: bool = False
    """Dynamic-team maps: each test point also plays test_episodes on the scenario's test_sizes (CAMA's
    generalisation test; set them with env_args.test_sizes), logged as test/gen_return_mean and
    test/gen_win_rate."""
    log_interval: int = 10_000
    """Env steps between train/, losses/ and sight/ summaries."""
    save_interval: int = 50_000
    """Env steps between checkpoints (a killed run loses at most this much)."""
    keep_checkpoints: int = 0
    """Model files (checkpoints/model_<step>.pt) kept, the newest; 0 keeps every one (EPyMARL's behaviour)."""
    save_buffer: bool = True
    """Put the replay buffer in the resume checkpoint, so a resumed run continues exactly."""
    env_args: Mapping[str, Any] = field(default_factory=dict)
    """Env options and scenario overrides passed to make_vec_env (e.g. state: global, episode_limit: 50)."""
    sight: SightSpec = field(default_factory=SightSpec)
    """Sight-range controller: mode, ranges, ucb_c, ucb_window."""
    algo: Any = None
    """The learner's hyperparameters (flat keys in YAML), e.g. a QLearningConfig."""

    def to_dict(self) -> dict[str, Any]:
        """The flat YAML form (what `config.yaml` holds and `parse_config` reads)."""
        out: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            if f.name in ("algo", "sight", "env_args"):
                continue
            out[f.name] = getattr(self, f.name)
        out.update(dataclasses.asdict(self.algo))
        out["env_args"] = dict(self.env_args)
        out["sight"] = self.sight.to_dict()
        return out


RUN_FIELDS = tuple(f.name for f in dataclasses.fields(TrainConfig) if f.name not in ("algo",))


# ----- typed reading of dataclass fields -------------------------------------------------------------
def _read(fields: Fields, name: str, hint: Any, default: Any) -> Any:
    origin = typing.get_origin(hint)
    if hint is bool:
        return fields.bool(name, default)
    if hint is int:
        return fields.int(name, default)
    if hint is float:
        return fields.float(name, default)
    if hint is str:
        return fields.str(name, default)
    if origin in (typing.Union, types.UnionType) and type(None) in typing.get_args(hint):
        value = fields.raw(name, default)
        if value is not None and not isinstance(value, str):
            fields.fail(name, "a string or null", value)
        return value
    if origin is tuple:
        value = fields.raw(name, default)
        ok = isinstance(value, (list, tuple)) and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
        if not ok:
            fields.fail(name, "a list of numbers", value)
        return tuple(float(v) for v in value)
    raise TypeError(f"no reader for field {name} of type {hint}")


@functools.lru_cache(maxsize=None)
def _type_hints(cls: type) -> dict[str, Any]:
    """A dataclass's field types, evaluated once (a sweep's check reads hundreds of configs)."""
    return typing.get_type_hints(cls)


def read_dataclass(cls: type, fields: Fields, skip: tuple[str, ...] = ()) -> Any:
    """Read every field of `cls` from `fields` by its annotated type (defaults where absent)."""
    hints = _type_hints(cls)
    values = {}
    for f in dataclasses.fields(cls):
        if f.name in skip:
            continue
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
            default = f.default_factory()  # type: ignore[misc]
        else:
            default = _REQUIRED
        values[f.name] = _read(fields, f.name, hints[f.name], default)
    return values


@functools.lru_cache(maxsize=None)
def field_docs(cls: type) -> dict[str, str]:
    """The one-line docstrings under a dataclass's fields (CleanRL style), for `--help` (read once per class:
    `inspect.getsource` takes milliseconds, and an experiment file checks each of its settings). Read only."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    body = tree.body[0].body  # type: ignore[attr-defined]
    docs = {}
    for node, nxt in zip(body, body[1:]):
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and isinstance(nxt, ast.Expr) \
                and isinstance(getattr(nxt, "value", None), ast.Constant) and isinstance(nxt.value.value, str):
            docs[node.target.id] = " ".join(nxt.value.value.split())
    return docs


# ----- parsing a flat mapping into a TrainConfig -----------------------------------------------------
def parse_config(data: Mapping[str, Any], source: str) -> TrainConfig:
    """A flat mapping (a resolved config, or merged layers) -> a validated, frozen TrainConfig."""
    f = Fields(dict(data), source)
    learner = f.str("learner", "q_learning", choices=LEARNERS)
    algo_cls = LEARNERS[learner].config
    run = read_dataclass(TrainConfig, f, skip=("learner", "algo", "sight", "env_args"))
    algo = algo_cls(**read_dataclass(algo_cls, f))
    env_args = f.raw("env_args", {})
    if not isinstance(env_args, dict):
        f.fail("env_args", "a mapping of env options", env_args)
    s = f.sub("sight", {})
    sight_values = read_dataclass(SightSpec, s, skip=("settings", "per_type", "cost_table"))
    for entry in CONTROLLERS.values():  # every controller's constants, under their own flat keys
        sight_values.update(read_dataclass(entry.settings, s))
    sight_values["per_type"] = _read_mapping(s, "per_type",
                                             "a mapping of group (unit type or agent<i>) -> list of ranges",
                                             lambda v: isinstance(v, list) and v and all(_is_number(x) for x in v))
    sight_values["cost_table"] = _read_mapping(s, "cost_table", "a mapping of range -> cost", _is_number,
                                               key_ok=_is_number)
    s.done()
    f.done()
    try:
        sight = SightSpec.from_flat(sight_values)
    except ValueError as exc:
        raise ConfigError(f"{source}: field 'sight': {exc}") from None
    cfg = TrainConfig(learner=learner, env_args=dict(env_args), sight=sight, algo=algo, **run)
    _check(cfg, source)
    return cfg


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _read_mapping(f: Fields, name: str, expected: str, value_ok, key_ok=lambda k: isinstance(k, str) and k) -> tuple:
    """A mapping field of the sight block as (key, value) pairs, checked item by item."""
    value = f.raw(name, {})
    if value is None or value == {}:
        return ()
    if not isinstance(value, dict):
        f.fail(name, expected, value)
    for k, v in value.items():
        if not key_ok(k) or not value_ok(v):
            f.fail(f"{name}.{k}", expected, v)
    return tuple((k, tuple(v) if isinstance(v, list) else v) for k, v in value.items())


def _check(cfg: TrainConfig, source: str) -> None:
    def fail(name: str, expected: str) -> None:
        value = getattr(cfg, name) if hasattr(cfg, name) else getattr(cfg.algo, name)
        raise ConfigError(f"{source}: field '{name}': expected {expected}, got {value!r}", name)

    for name in ("t_max", "parallel_envs", "test_interval", "test_episodes", "test_parallel_envs", "log_interval",
                 "save_interval", "torch_threads"):
        if getattr(cfg, name) < 1:
            fail(name, "a positive integer")
    if cfg.t_max > MAX_T_MAX:
        fail("t_max", f"a budget of at most {MAX_T_MAX:,} env steps (10^12, about 4 months at 100k steps/s)")
    if cfg.keep_checkpoints < 0:
        fail("keep_checkpoints", "an integer >= 0 (0 keeps every model file)")
    if not 0 <= cfg.seed <= MAX_SEED:
        fail("seed", f"an integer in 0..{MAX_SEED} (2^64 - 1, torch's largest seed)")
    if cfg.device not in ("cpu", "cuda") and not cfg.device.startswith("cuda:"):
        fail("device", "cpu or cuda")
    if cfg.precision not in PRECISIONS:
        fail("precision", " or ".join(PRECISIONS))
    if cfg.runner not in RUNNERS:
        fail("runner", " or ".join(RUNNERS))
    if cfg.overlap_collection and cfg.runner != "parallel":
        fail("overlap_collection", "false unless runner is parallel (the episode runner's collection is a few "
                                   "percent of its time: benchmarks/bench_overlap.py)")
    for name, expected in cfg.algo.check():
        fail(name, expected)


def check_threads(cfg: TrainConfig, source: str) -> TrainConfig:
    """Refuse more torch threads than this machine gives the process, for a run about to start here (a
    run's config.yaml from a larger machine still reads: `eval` and `report` take it as it is)."""
    cores = usable_cores()
    if cfg.torch_threads > cores:
        raise ConfigError(f"{source}: field 'torch_threads': expected an integer in 1..{cores} (the CPU cores this "
                          f"process may use: more threads only compete, and OpenBLAS crashes creating tens of "
                          f"thousands), got {cfg.torch_threads}", "torch_threads")
    return cfg


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation without swapping (Linux's MemAvailable; else the
    free physical pages), or None where the OS says neither."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, OSError, ValueError):
        return None


def byte_size(n: float) -> str:
    for unit in ("bytes", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:,.0f} {unit}" if unit == "bytes" else f"{n:,.1f} {unit}"
        n /= 1024
    return f"{n:.1f} PiB"


def check_buffer_memory(cfg: TrainConfig, source: str, n_agents: int, episode_limit: Any) -> TrainConfig:
    """Refuse, before torch loads, a replay buffer that cannot fit: each of its `buffer_size` episodes
    holds at least an int64 action and one available-action flag per agent and step (the buffer itself
    checks its exact size when it is made)."""
    capacity = getattr(cfg.algo, "buffer_size", 0)
    if not isinstance(episode_limit, int) or isinstance(episode_limit, bool) or episode_limit < 1:
        return cfg  # (a bad env_args.episode_limit is the env's to refuse, by name)
    floor = episode_limit * n_agents * 9
    available = available_memory()
    if available is not None and capacity * floor > available:
        raise ConfigError(f"{source}: field 'buffer_size': {capacity:,} episodes would take over "
                          f"{byte_size(capacity * floor)} (at least {byte_size(floor)} an episode), over the "
                          f"{byte_size(available)} of memory available; at most {available // floor:,} fit",
                          "buffer_size")
    return cfg


def usable_cores() -> int:
    """The CPU cores this process may run on (its affinity mask where the OS has one), the bound of
    `torch_threads`."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


# ----- the layers ------------------------------------------------------------------------------------
def known_keys() -> dict[str, str]:
    """Every settable key (for `--set` and `--help`) -> its one-line doc."""
    docs = {k: v for k, v in field_docs(TrainConfig).items() if k not in ("algo", "sight", "env_args", "scenario",
                                                                         "trainer")}
    for entry in LEARNERS.values():
        docs.update(field_docs(entry.config))
    docs.update({f"sight.{k}": v for k, v in field_docs(SightSpec).items() if k != "settings"})
    for name, entry in CONTROLLERS.items():
        docs.update({f"sight.{k}": f"{v} ({name})" for k, v in field_docs(entry.settings).items()})
    docs["env_args.KEY"] = field_docs(TrainConfig)["env_args"]
    return docs


def _merge(base: dict, over: Mapping) -> dict:
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = _merge(dict(out[k]), v)
        else:
            out[k] = v
    return out


def _set_dotted(data: dict, key: str, value: Any) -> None:
    node = data
    parts = key.split(".")
    for part in parts[:-1]:
        child = node.get(part)
        if not isinstance(child, dict):
            child = {}
            node[part] = child
        node = child
    node[parts[-1]] = value


def parse_set(items: list[str]) -> dict[str, Any]:
    """`--set key=value` strings -> {key: YAML-parsed value}, rejecting unknown keys by name."""
    keys = known_keys()
    plain = {k for k in keys if "." not in k}
    sight_keys = {k for k in keys if k.startswith("sight.")}
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected key=value")
        key, text = item.split("=", 1)
        key = key.strip()
        ok = key in plain or key in sight_keys or (key.startswith("env_args.") and len(key) > len("env_args."))
        if not ok:
            raise ConfigError(f"--set {key}: no such setting; settable keys: {', '.join(sorted(keys))}")
        try:
            out[key] = parse_yaml(text) if text.strip() else None
        except yaml.YAMLError:
            out[key] = text
        except ConfigError as exc:  # a bound crossed (an alias bomb), a duplicate key
            raise ConfigError(f"--set {key}: {exc}") from None
    return out


def resolve_config(scenario: str, trainer: str, set_items: Mapping[str, Any] | None = None,
                   flags: Mapping[str, Any] | None = None, flags_source: str = "command line",
                   set_origins: Mapping[str, str] | None = None) -> TrainConfig:
    """Layer defaults < trainer file < its env-kind override < --set < flags, then validate. A bad
    value is blamed on the layer that gave it (`flags_source` names where the flags came from,
    `set_origins` where a set item came from when not from --set: a method's switch)."""
    scen = load_scenario(scenario)  # the first name first: a misspelt scenario is named before the trainer
    kind = scen.kind
    path = trainer_path(trainer)
    data = load_yaml(path)
    overrides = data.pop("env_overrides", {}) or {}
    if not isinstance(overrides, dict):
        raise ConfigError(f"{path}: field 'env_overrides': expected a mapping of env kind -> settings, "
                          f"got {type(overrides).__name__}")
    for name, values in overrides.items():
        if name not in ENV_KINDS:
            raise ConfigError(f"{path}: field 'env_overrides.{name}': unknown env kind (known kinds: "
                              f"{', '.join(ENV_KINDS)})")
        if not isinstance(values, dict):
            raise ConfigError(f"{path}: field 'env_overrides.{name}': expected a mapping of settings, got "
                              f"{type(values).__name__}")
    for key in ("scenario", "trainer"):
        if key in data:
            raise ConfigError(f"{path}: field '{key}': set by the command line, not by a trainer file")
    data = _merge(data, overrides.get(kind, {}))
    data["scenario"] = str(scenario)
    data["trainer"] = path.stem
    layers = [f"{path}", f"env_overrides.{kind}" if kind in overrides else None]
    for key, value in (set_items or {}).items():
        _set_dotted(data, key, value)
    if set_items:
        layers.append("--set " + ", ".join(set_items))
    origin = {key: f"{path} (env_overrides.{kind})" for key in overrides.get(kind, {})}
    origin.update({key.split(".")[0]: (set_origins or {}).get(key, f"--set {key}") for key in (set_items or {})})
    for key, value in (flags or {}).items():
        if value is not None:
            _set_dotted(data, key, value)
            origin[key] = flags_source
    source = " + ".join(x for x in layers if x)
    try:
        cfg = check_threads(parse_config(data, source), source)
        return check_buffer_memory(cfg, source, scen.n_agents, cfg.env_args.get("episode_limit", scen.episode_limit))
    except ConfigError as exc:
        top = (exc.field or "").split(".")[0].split("[")[0]
        if top in origin and str(exc).startswith(f"{source}: "):
            raise ConfigError(f"{origin[top]}: {str(exc)[len(source) + 2:]}", exc.field) from None
        raise


def run_dir_for(cfg: TrainConfig, out: str | Path = "runs", variant: str | None = None) -> Path:
    """runs/<scenario>/<trainer>/<variant>/seed<k>, each name checked to be one folder name (`output_paths.under`:
    a ValueError names the one that is not)."""
    return under(out, scenario_label(cfg.scenario), cfg.trainer, variant or cfg.sight.variant(), f"seed{cfg.seed}",
                 what="a run folder's name")


def load_run_config(run_dir: str | Path) -> TrainConfig:
    path = Path(run_dir) / "config.yaml"
    if not path.is_file():
        raise ConfigError(f"{run_dir}: not a run folder (no config.yaml)")
    return parse_config(load_yaml(path), str(path))


def write_run_config(cfg: TrainConfig, run_dir: str | Path) -> Path:
    path = Path(run_dir) / "config.yaml"
    files.write_atomic([(path, yaml.safe_dump(cfg.to_dict(), sort_keys=False).encode())])  # resume reads it
    return path


def replace(cfg: TrainConfig, **changes: Any) -> TrainConfig:
    return dataclasses.replace(cfg, **changes)
