"""The environment interface every trainer uses: a batch of N environments of one scenario (`VecEnv`);
SMAC's single-environment API on top of it is `envs.single_env.SingleEnv`.

The sight range d is a parameter of the observation function Z(s, n, d) (paper, section 3.1):
`set_sight_range` changes it between episodes, and observations are computed lazily from the current
state and d, so setting d right after an automatic reset gives the new episode's first observation
under the new range. The observation size never depends on d.

Every env holds one range per agent, an (n_envs, n_agents) array (`sight_ranges`): a shared range is
the case where an env's agents all have the same one, so there is one code path. `set_sight_range`
sets one range per env (or one for all); `set_agent_sight_ranges` sets one per agent.
"""
from __future__ import annotations

import warnings
from abc import ABC, abstractmethod
from typing import Any, Sequence

import numpy as np


def shown(value: Any) -> str:
    """A value as an error message shows it: its repr, or the first 60 characters of a longer one than
    80 (an integer of 400 digits or a list of a million ranges would drown the message)."""
    text = repr(value)
    return text if len(text) <= 80 else f"{text[:60]}... ({len(text):,} characters)"


def sight_matrix(d: Any, n_rows: int, n_agents: int, max_sight_range: float, per_agent: bool = False,
                 who: str = "sight range") -> np.ndarray:
    """Validate sight ranges and broadcast them to an (n_rows, n_agents) array: the one place an env
    reads ranges. Shared (`per_agent=False`): one value, or one per row (env). Per agent: one per agent
    (the same for every row), or an (n_rows, n_agents) array."""
    if per_agent:
        arr = check_sight_range(d, max_sight_range, who, max_ndim=2)
        if arr.shape not in ((n_agents,), (n_rows, n_agents)):
            raise ValueError(f"{who}: expected {n_agents} ranges (one per agent) or an array of shape "
                             f"({n_rows}, {n_agents}), got shape {arr.shape}")
        return np.broadcast_to(arr, (n_rows, n_agents)).copy()
    arr = check_sight_range(d, max_sight_range, who, n=n_rows)
    return np.repeat(arr.reshape(-1, 1), n_agents, axis=1) if arr.size == n_rows else np.full((n_rows, n_agents),
                                                                                                float(arr.reshape(-1)[0]))


def check_sight_range(d: Any, max_sight_range: float, who: str = "sight range", n: int | None = None,
                      max_ndim: int = 1) -> np.ndarray:
    """Validate one or many sight ranges: numbers (not strings or bools), positive, finite, no larger
    than the env can serve, and, with `n`, either one value or exactly `n` (one per env addressed);
    `max_ndim` 2 admits an (envs, agents) array (per-agent ranges, shaped by `sight_matrix`).

    The one place sight input is checked: every entry point (constructor, reset, set_sight_range,
    set_agent_sight_ranges) reaches it through `sight_matrix`.
    """
    if d is None or isinstance(d, (str, bytes, bool, np.bool_)):
        raise ValueError(f"{who} must be a number or a list of numbers, got {shown(d)}")
    if isinstance(d, (list, tuple)) and any(isinstance(x, (bool, np.bool_))
                                            for x in np.ravel(np.asarray(d, dtype=object))):
        raise ValueError(f"{who} must be numbers (not bool values), got {shown(d)}")
    above = f"{who} {shown(d)} is above this environment's maximum sight range {max_sight_range:g}"
    try:
        arr = np.asarray(d)
        if arr.dtype == object:  # integers beyond 64 bits: compare them as floats (an overflow is +inf)
            arr = np.asarray(d, dtype=np.float64)
    except OverflowError:
        raise ValueError(above) from None
    except (ValueError, TypeError):  # ragged nested lists, objects that are not numbers
        raise ValueError(f"{who} must be a number or a flat list of numbers, got {shown(d)}") from None
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"{who} must be numbers (not {arr.dtype.name} values), got {shown(d)}")
    if arr.ndim > max_ndim or (n is not None and arr.ndim == 1 and arr.shape[0] != n):
        count = f"one value or {n} (one per env)" if n is not None else "one value or a flat list"
        got = arr.shape[0] if arr.ndim == 1 else arr.shape
        raise ValueError(f"{who}: expected {count}, got {got} values: {shown(d)}"
                         + ("; use set_agent_sight_ranges for one range per agent" if arr.ndim > 1 else ""))
    arr = arr.astype(np.float64)
    if arr.size == 0 or not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{who} must be positive and finite, got {shown(d)}")
    if np.any(arr > max_sight_range + 1e-9):
        raise ValueError(above)
    return arr


MAX_N_ENVS = 1024
"""Most envs in one `VecEnv`. 1024 envs of a combat map as large as the scenario bounds allow in units
(64 a side, `benchmarks/combat_64v64.yaml`) peaked at 5.5 GB (pymunk spaces, observations, states and
their copies) of this machine's 24 GB, leaving the rest to the learner and its replay buffer; the grid
worlds' bounds (`scenario.grid`) keep theirs smaller."""


def check_n_envs(n_envs: Any) -> int:
    if isinstance(n_envs, (bool, np.bool_)) or not isinstance(n_envs, (int, np.integer)) or n_envs < 1:
        raise ValueError(f"n_envs must be a positive integer, got {n_envs!r}")
    if n_envs > MAX_N_ENVS:
        raise ValueError(f"n_envs must be at most {MAX_N_ENVS:,} (the bound for one VecEnv), got {int(n_envs)}")
    return int(n_envs)


def check_seed(seed: Any, who: str = "seed") -> int | None:
    """None, or a non-negative integer (numpy's SeedSequence takes any size; a float is refused, not cut)."""
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"{who} must be None or a non-negative integer, got {seed!r}")
    return int(seed)


def reset_options(options: Any, strict: bool = True) -> Any:
    """The sight range a gymnasium or PettingZoo `reset(options=...)` asks for: options are None or a
    dict whose one key is 'sight_range'; without `strict` other keys are let pass with a warning that names
    them (PettingZoo's API test resets with options of its own, `{'options': 1}`)."""
    if options is None:
        return None
    if not isinstance(options, dict):
        raise ValueError(f"options must be None or a dict (e.g. {{'sight_range': 6}}), got {options!r} "
                         f"({type(options).__name__})")
    unknown = sorted(set(options) - {"sight_range"}, key=str)
    if unknown and strict:
        raise ValueError(f"unknown reset option(s) {unknown}; the one option is 'sight_range'")
    if unknown:
        warnings.warn(f"reset: unknown option(s) {unknown} ignored; the one option is 'sight_range'", stacklevel=3)
    return options.get("sight_range")


def check_flag(value: Any, who: str) -> bool:
    """A true/false option: a bool (numpy's too), never a string ('no' would read as true) or a number."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{who} must be True or False, got {value!r} ({type(value).__name__})")
    return bool(value)


class VecEnv(ABC):
    """N environments of one scenario stepped together, with SMAC's API and a leading env axis.

    `step` takes actions shaped (n_envs, n_agents) and returns `(rewards, terminated, infos)`, each of
    length n_envs. With `autoreset` (the default) a finished env resets itself at once: its info then
    carries `episode` (return, length, outcome, sight range) and the episode's `final_obs`,
    `final_state` and `final_avail_actions`. A timeout is reported as `terminated` with
    `info["episode_limit"] = True` (SMAC's convention): trainers bootstrap through it.
    """

    n_envs: int
    n_agents: int
    n_actions: int
    obs_dim: int
    state_dim: int
    episode_limit: int
    max_sight_range: float
    return_scale: float
    name: str
    FINAL_FIELDS: tuple[str, ...] = ("obs", "state", "avail_actions")
    """Values (`get_<name>()`) an ended episode's info carries as `final_<name>`."""

    def __init__(self, n_envs: int, sight_range: Any, autoreset: bool):
        self.n_envs = check_n_envs(n_envs)
        self.autoreset = check_flag(autoreset, "autoreset")
        self._closed = False
        self._sight = sight_matrix(sight_range, self.n_envs, self.n_agents, self.max_sight_range)
        """(n_envs, n_agents): each agent's current sight range."""
        self._ep_return = np.zeros(self.n_envs)
        self._ep_length = np.zeros(self.n_envs, dtype=np.int64)
        self._ep_sight = self._sight.copy()
        self._finished = np.zeros(self.n_envs, dtype=bool)
        self._flat_base = np.arange(self.n_envs * self.n_agents, dtype=np.int64).reshape(
            self.n_envs, self.n_agents) * self.n_actions
        self._needs_reset = True
        self._invalidate()

    # ----- what a concrete environment provides ---------------------------------------------------
    @abstractmethod
    def _seed(self, seed: int | None) -> None:
        """Reseed the env's generators: env i draws from a generator seeded by (seed, i)."""

    @abstractmethod
    def _reset_envs(self, env_ids: np.ndarray) -> None:
        """Start a new episode in the given envs."""

    @abstractmethod
    def _step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[dict]]:
        """Advance all envs one step with validated int actions; return rewards, terminated, infos."""

    @abstractmethod
    def _compute_obs(self) -> np.ndarray:
        """(n_envs, n_agents, obs_dim) float32 observations under the current sight ranges."""

    @abstractmethod
    def _compute_state(self) -> np.ndarray:
        """(n_envs, state_dim) float32 states."""

    @abstractmethod
    def _compute_avail(self) -> np.ndarray:
        """(n_envs, n_agents, n_actions) int8 masks of available actions."""

    def render(self, env_id: int = 0) -> np.ndarray:
        """An RGB frame (H, W, 3) uint8 of one env."""
        raise NotImplementedError(f"{type(self).__name__} has no renderer")

    def close(self) -> None:
        """Release resources; the env cannot be used afterwards (subclasses call this last)."""
        self._closed = True
        self._invalidate()  # nothing cached is served after close

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError(f"{self.name}: this env is closed; make a new one")

    def extra_env_info(self) -> dict:
        return {}

    unit_type_names: tuple[str, ...] = ("agent",)
    """Names of the agents' unit types (what `--dsr-per-type` groups by); grid worlds have one."""

    def agent_type_ids(self) -> np.ndarray:
        """(n_envs, n_agents) int64: each agent's index in `unit_type_names` this episode; -1 for an
        empty slot."""
        return np.zeros((self.n_envs, self.n_agents), dtype=np.int64)

    # ----- the interface ---------------------------------------------------------------------------
    def _invalidate(self) -> None:
        self._obs = self._state = self._avail = None

    def reset(self, seed: int | None = None, sight_range: Any = None) -> tuple[np.ndarray, np.ndarray]:
        """Reset every env; optionally reseed (reproducible episodes) and set the sight range first."""
        self._check_open()
        seed = check_seed(seed)
        if sight_range is not None:
            self._sight[:] = sight_matrix(sight_range, self.n_envs, self.n_agents, self.max_sight_range)
        if seed is not None:
            self._seed(seed)
        ids = np.arange(self.n_envs)
        self._reset_envs(ids)
        self._begin_episodes(ids)
        self._needs_reset = False
        return self.get_obs(), self.get_state()

    def reset_envs(self, env_ids: Sequence[int] | np.ndarray) -> None:
        """Start new episodes in `env_ids` only (a partial reset, for frameworks that reset envs
        themselves, as TorchRL does); the others go on. Their generators go on too: no reseeding."""
        self._check_open()
        if self._needs_reset:
            raise RuntimeError("call reset() before reset_envs()")
        ids = self._check_env_ids(env_ids)
        if ids.size:
            self._reset_envs(ids)
            self._begin_episodes(ids)

    def _begin_episodes(self, ids: np.ndarray) -> None:
        self._ep_return[ids] = 0.0
        self._ep_length[ids] = 0
        self._ep_sight[ids] = self._sight[ids]
        self._finished[ids] = False
        self._invalidate()

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, list[dict]]:
        self._check_open()
        if self._needs_reset:
            raise RuntimeError("call reset() before step()")
        if not self.autoreset and self._finished.any():
            raise RuntimeError("the episode is over: call reset() before stepping again")
        acts = self._check_actions(actions)
        rewards, terminated, infos = self._step(acts)
        self._invalidate()
        self._ep_return += rewards
        self._ep_length += 1
        done = np.flatnonzero(terminated)
        if done.size:
            finals = {name: getattr(self, f"get_{name}")() for name in self.FINAL_FIELDS}
            for i in done:
                info = infos[i]
                info["episode"] = {
                    "return": float(self._ep_return[i]),
                    "length": int(self._ep_length[i]),
                    "sight_range": float(self._ep_sight[i].max()),
                    "sight_ranges": self._ep_sight[i].tolist(),
                    **{k: info[k] for k in ("battle_won", "episode_limit") if k in info},
                }
                for name, values in finals.items():
                    info[f"final_{name}"] = values[i].copy()
            if self.autoreset:
                self._reset_envs(done)
                self._begin_episodes(done)
            else:
                self._finished[done] = True
        return rewards, terminated, infos

    def _check_actions(self, actions: Any) -> np.ndarray:
        # The common case first (an int array of the right shape, every action available): a few
        # microseconds instead of about 50. Anything else takes the slow path, which normalises other
        # inputs and explains a rejected action.
        if (type(actions) is np.ndarray and actions.shape == (self.n_envs, self.n_agents)
                and actions.dtype.kind in "iu"):
            acts = actions.astype(np.int64)
            avail = self.get_avail_actions()
            if acts.size <= 8:  # plain Python beats numpy's per-call cost on a few agents
                n = self.n_actions
                if all(0 <= a < n and ok[a] for row, oks in zip(acts.tolist(), avail.tolist())
                       for a, ok in zip(row, oks)):
                    return acts
            elif not np.count_nonzero(acts.view(np.uint64) >= self.n_actions):  # negatives wrap to huge
                chosen = avail.reshape(-1)[self._flat_base + acts]
                if np.count_nonzero(chosen) == chosen.size:
                    return acts
        return self._check_actions_slow(actions)

    def _check_actions_slow(self, actions: Any) -> np.ndarray:
        try:
            acts = np.asarray(actions)
        except Exception:  # ragged nested sequences
            raise ValueError(f"actions must be an array of shape ({self.n_envs}, {self.n_agents}) of ints") from None
        if acts.ndim == 1 and self.n_envs == 1:
            acts = acts[None]
        if acts.shape != (self.n_envs, self.n_agents):
            raise ValueError(
                f"expected {self.n_agents} actions per env for {self.n_envs} env(s) (shape "
                f"({self.n_envs}, {self.n_agents})), got shape {acts.shape}")
        if acts.dtype.kind not in "iu":
            whole = np.asarray(actions, dtype=object).reshape(acts.shape)
            if not all(isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_)) for x in whole.flat):
                if acts.dtype.kind == "f" and np.all(acts == np.round(acts)):
                    raise ValueError(f"actions must be integers, got floats {acts.tolist()}")
                raise ValueError(f"actions must be integers, got dtype {acts.dtype}")
            acts = whole  # integers no one numpy dtype holds (beyond 64 bits, or mixed with uint64)
        avail = self.get_avail_actions()
        given = acts
        bad_range = ((acts < 0) | (acts >= self.n_actions)).astype(bool)  # on the values given, not wrapped
        acts = np.where(bad_range, 0, acts).astype(np.int64)
        ok = ~bad_range & (np.take_along_axis(avail, acts[..., None], -1)[..., 0] > 0)
        if not ok.all():
            e, a = map(int, np.argwhere(~ok)[0])
            where = f"env {e}, " if self.n_envs > 1 else ""
            if bad_range[e, a]:
                raise ValueError(f"{where}agent {a}: action {shown(int(given[e, a]))} is out of range "
                                 f"0..{self.n_actions - 1}")
            act = int(acts[e, a])
            legal = np.flatnonzero(avail[e, a]).tolist()
            raise ValueError(f"{where}agent {a}: action {act} ({self.action_name(act)}) is not available; "
                             f"available actions: {legal}")
        return acts

    def action_name(self, action: int) -> str:
        return str(action)

    def get_obs(self) -> np.ndarray:
        if self._obs is None:
            self._check_open()
            self._obs = self._compute_obs()
        return self._obs

    def get_state(self) -> np.ndarray:
        if self._state is None:
            self._check_open()
            self._state = self._compute_state()
        return self._state

    def get_avail_actions(self) -> np.ndarray:
        if self._avail is None:
            self._check_open()
            self._avail = self._compute_avail()
        return self._avail

    @property
    def sight_range(self) -> np.ndarray:
        """The current sight range of each env, shape (n_envs,): its agents' largest (their common
        range when shared)."""
        return self._sight.max(axis=1)

    @property
    def sight_ranges(self) -> np.ndarray:
        """The current sight range of each agent of each env, shape (n_envs, n_agents)."""
        return self._sight.copy()

    def set_sight_range(self, d: Any, env_ids: Sequence[int] | np.ndarray | None = None) -> None:
        """Set d for all envs (one value, or one per env), or for `env_ids` only; every agent of an
        env gets its range.

        Called at an episode boundary (for an env that just reset itself, before its first action),
        it also sets the range that the new episode reports in its `episode` info.
        """
        self._set_sight(d, env_ids, per_agent=False)

    def set_agent_sight_ranges(self, d: Any, env_ids: Sequence[int] | np.ndarray | None = None) -> None:
        """Set one range per agent: `d` is (n_agents,) for every env of `env_ids` (default: all), or
        (len(env_ids), n_agents). Episode infos then report `sight_ranges` per agent."""
        self._set_sight(d, env_ids, per_agent=True)

    def _set_sight(self, d: Any, env_ids: Sequence[int] | np.ndarray | None, per_agent: bool) -> None:
        self._check_open()
        ids = np.arange(self.n_envs) if env_ids is None else self._check_env_ids(env_ids)
        self._sight[ids] = sight_matrix(d, len(ids), self.n_agents, self.max_sight_range, per_agent)
        fresh = ids[self._ep_length[ids] == 0]
        self._ep_sight[fresh] = self._sight[fresh]
        self._invalidate()  # observations, and anything derived from them (a concat_obs state), change

    def _check_env_ids(self, env_ids: Any) -> np.ndarray:
        """Env indices in 0..n_envs-1 (a negative index would silently address an env from the end)."""
        try:
            ids = np.asarray(env_ids)
        except ValueError:
            raise ValueError(f"env_ids must be a list of env indices, got {env_ids!r}") from None
        if ids.ndim > 1:
            raise ValueError(f"env_ids must be a flat list of env indices, got an array of shape {ids.shape}")
        ids = ids.reshape(-1)
        if ids.size and (ids.dtype.kind not in "iu" or ids.min() < 0 or ids.max() >= self.n_envs):
            raise ValueError(f"env_ids must be integers in 0..{self.n_envs - 1}, got {env_ids!r}")
        return ids.astype(np.int64)

    def get_env_info(self) -> dict:
        return {
            "state_shape": self.state_dim,
            "obs_shape": self.obs_dim,
            "n_actions": self.n_actions,
            "n_agents": self.n_agents,
            "episode_limit": self.episode_limit,
            "max_sight_range": self.max_sight_range,
            "return_scale": self.return_scale,
            **self.extra_env_info(),
        }

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
