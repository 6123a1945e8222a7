"""A TorchRL env over a `VecEnv`: the scenario's N envs as one `EnvBase` of batch size [N], stepped in one
call, so TorchRL's collectors and BenchMARL get the batched simulator rather than N envs stepped one at
a time. Needs the `torchrl` extra (`pip install torch==2.13.0 -e ".[torchrl]"`); the package itself
never imports this module.

TorchRL's multi-agent convention, as its PettingZoo and SMACv2 wrappers lay it out (one group,
"agents", of the scenario's `n_agents`; shapes below after the batch dimension [N]):

    ("agents", "observation")   (n_agents, obs_dim) float32   Z(s, n_i, d) under each env's current d
    ("agents", "action_mask")   (n_agents, n_actions) bool    the actions available at the next step
    ("agents", "action")        (n_agents,) int64             categorical actions
    ("agents", "reward")        (n_agents, 1) float32         the team reward, for every agent
    ("agents", "done" | "terminated" | "truncated")  (n_agents, 1) bool, and the same at the root (1,)
    "state"                     (state_dim,) float32          the env's centralised state
    ("info", "battle_won" | "episode_limit")  bool            set on the step that ends an episode
    ("info", "sight_range")     float32                       the episode's d (its agents' largest)

Actions must be available (`action_mask`): an unavailable one is refused with the env, agent and the
actions available, as `VecEnv` refuses it. TorchRL's `RandomPolicy` over a `TransformedEnv` (BenchMARL's
`off_policy_init_random_frames`) samples from a copy of the action spec that does not follow the mask;
with `replace_unavailable=True` an unavailable action is replaced by the agent's lowest available one
(the gymnasium adapter's rule). The env's own `rand_action` follows the mask.

Reaching the episode limit is a truncation (`truncated`, `info.episode_limit`), not a termination, so
TorchRL's value estimators bootstrap through it. Dead or padded combat agents stay in the group with
only the no-op available (as in SMAC).

Resets. The `VecEnv` resets a finished env inside `step` (its `final_obs` is what this env returns as
the step's observation); TorchRL then asks for a partial reset (`_reset` with a mask), which serves
that new episode's first observation. An env that has not been stepped since its episode began is
served as it is, any other masked env starts a new episode, so for the same seed and actions the
episodes are those of `VecEnv` itself (`tests/test_torchrl.py`). `set_seed(s)` reseeds and restarts
every env, as `VecEnv.reset(seed=s)` does.

Sight. `set_sight_range(d, env_ids)` sets each env's d (from its next episode on, when called at an
episode boundary); a reset tensordict may carry `sight_range` ([N] or [N, 1]) for the envs it resets.
With `sight_controller` (a `smaclite_dsr.sight` controller, e.g. DSR's `SlidingWindowUCB`, built with
the scenario's `return_scale`), the env chooses each episode's d itself: `select(t_env)` at every
episode start, `update(d, return)` at every episode end, an episode cut by a reset included (the
`-dsr` gymnasium ids' behaviour, `smaclite_dsr.adapters.sight_choosing_env`).
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from smaclite_dsr.envs.base import VecEnv, check_seed
from smaclite_dsr.envs.factory import make_vec_env

GROUP = "agents"
"""The one agent group (TorchRL's default group name for agents that share a team)."""
OBS_BOUND = 1e6
"""Observation bounds, as the gymnasium and PettingZoo adapters declare them."""


class TorchRLEnv(EnvBase):
    """N envs of one scenario as a TorchRL `EnvBase` of batch size [N] (see the module docstring).

    `scenario` is a scenario name, YAML path or loaded scenario (then `n_envs`, `sight_range`, `seed`
    and keyword options go to `make_vec_env`), or a `VecEnv` built with `autoreset=True`.
    """

    def __init__(self, scenario: str | Path | Any | VecEnv, n_envs: int = 1, sight_range: Any = None,
                 seed: int | None = None, device: Any = "cpu", sight_controller: Any = None,
                 replace_unavailable: bool = False, **kwargs: Any):
        if isinstance(scenario, VecEnv):
            if kwargs or sight_range is not None or seed is not None:
                raise TypeError("a VecEnv is used as built: give n_envs, sight_range, seed and options to "
                                "make_vec_env, or pass the scenario's name instead")
            if not scenario.autoreset:
                raise ValueError("TorchRLEnv needs a VecEnv with autoreset=True (it serves the new episode "
                                 "of a finished env at TorchRL's partial reset)")
            vec = scenario
        else:
            vec = make_vec_env(scenario, n_envs, sight_range=sight_range, seed=seed, autoreset=True, **kwargs)
        if sight_controller is not None and not all(callable(getattr(sight_controller, m, None))
                                                    for m in ("select", "update")):
            raise TypeError(f"sight_controller must have select(t_env) and update(d, episode_return) (a "
                            f"smaclite_dsr.sight controller), got {sight_controller!r}")
        if not isinstance(replace_unavailable, (bool, np.bool_)):
            raise ValueError(f"replace_unavailable must be True or False, got {replace_unavailable!r}")
        super().__init__(device=device, batch_size=torch.Size([vec.n_envs]))
        self.replace_unavailable = bool(replace_unavailable)
        self.vec = vec
        self.sight_controller = sight_controller
        self.n_agents, self.n_actions = vec.n_agents, vec.n_actions
        self.episode_limit = vec.episode_limit
        self.group_map = {GROUP: [f"agent_{i}" for i in range(vec.n_agents)]}
        self._make_specs()
        n = vec.n_envs
        self._at_start = np.zeros(n, dtype=bool)
        """Envs whose current episode has begun and not yet been stepped (served as they are by _reset)."""
        self._started = False
        self._ep_return = np.zeros(n)
        self._told = np.zeros(n, dtype=bool)
        """Envs whose episode plays the controller's d (not one given by a reset or set_sight_range)."""
        self._t_env = 0
        self._won = np.zeros(n, dtype=bool)
        self._timeout = np.zeros(n, dtype=bool)
        self._next_start: tuple[dict, dict] | None = None
        """The first data of the episodes the last step began (for `maybe_reset`), or None."""

    # ----- specs -----------------------------------------------------------------------------------
    def _make_specs(self) -> None:
        n, a, vec, dev = self.vec.n_envs, self.n_agents, self.vec, self.device
        flag = lambda *shape: Categorical(2, shape=torch.Size((n, *shape)), dtype=torch.bool, device=dev)  # noqa: E731
        self.full_action_spec = Composite({GROUP: Composite(
            {"action": Categorical(self.n_actions, shape=(n, a), dtype=torch.int64, device=dev)},
            shape=(n, a))}, shape=(n,), device=dev)
        self.full_observation_spec = Composite({
            GROUP: Composite({
                "observation": Bounded(-OBS_BOUND, OBS_BOUND, shape=(n, a, vec.obs_dim), dtype=torch.float32,
                                       device=dev),
                "action_mask": flag(a, self.n_actions),
            }, shape=(n, a)),
            "state": Bounded(-OBS_BOUND, OBS_BOUND, shape=(n, vec.state_dim), dtype=torch.float32, device=dev),
            "info": Composite({
                "battle_won": flag(), "episode_limit": flag(),
                "sight_range": Bounded(0.0, vec.max_sight_range, shape=(n,), dtype=torch.float32, device=dev),
            }, shape=(n,)),
        }, shape=(n,), device=dev)
        self.full_reward_spec = Composite({GROUP: Composite(
            {"reward": Unbounded(shape=(n, a, 1), dtype=torch.float32, device=dev)}, shape=(n, a))},
            shape=(n,), device=dev)
        self.full_done_spec = Composite({
            "done": flag(1), "terminated": flag(1), "truncated": flag(1),
            GROUP: Composite({"done": flag(a, 1), "terminated": flag(a, 1), "truncated": flag(a, 1)}, shape=(n, a)),
        }, shape=(n,), device=dev)
        self._mask_spec = self.full_action_spec[GROUP, "action"]

    # ----- TorchRL's hooks -------------------------------------------------------------------------
    def _set_seed(self, seed: int | None) -> None:
        """Reseed and restart every env, as `VecEnv.reset(seed=seed)` does (the next reset serves them)."""
        self._report(np.arange(self.vec.n_envs))
        self.vec.reset(seed=check_seed(seed))
        self._started = True
        self._begun(np.arange(self.vec.n_envs))

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> TensorDictBase:
        sight = None
        mask = self._reset_mask(tensordict)
        if tensordict is not None and "sight_range" in tensordict.keys():
            sight = tensordict.get("sight_range").detach().cpu().numpy().reshape(self.vec.n_envs)
        return self._restart(mask, sight)

    def step(self, tensordict: TensorDictBase) -> TensorDictBase:
        """TorchRL's `step` without its generic processing of the result (reshaping rewards, completing
        done flags, merging preset entries), which this env's data never need: they come complete and
        shaped as the specs say (`check_env_specs`). It took about 0.2 ms of every step. A partial step
        (`_step` entries), preset `next` entries or another batch shape take TorchRL's own path."""
        if (tensordict.batch_size != self.batch_size or "_step" in tensordict.keys()
                or "next" in tensordict.keys() or tensordict.device != self.device):
            return super().step(tensordict)
        tensordict._set_str("next", self._step(tensordict), validated=True, inplace=False, non_blocking=False)
        return tensordict

    def maybe_reset(self, tensordict: TensorDictBase) -> TensorDictBase:
        """TorchRL's partial reset after a step (`step_and_maybe_reset`, the collectors' path), served
        directly: the `VecEnv` began the finished envs' next episodes in the step, whose first data
        `_step` kept, so they replace the step's entries (for every env: the others' are the same)
        without TorchRL's generic masked merge, which took about half of the adapter's time at 32 envs.
        A `TransformedEnv` resets through `_reset`; both give the same data (`tests/test_torchrl.py`)."""
        done = tensordict.get("done", None)
        if done is None or not bool(done.any()):
            return tensordict
        if self._next_start is None or self.device.type != "cpu":  # not straight after a step: the generic path
            return super().maybe_reset(tensordict)
        group, root = self._next_start
        self._next_start = None
        self._won[:] = self._timeout[:] = False
        self._mask_spec.update_mask(group["action_mask"])
        # step_mdp made fresh containers (the step's own `next` keeps its entries): replace, unchecked
        for td, entries in ((tensordict._get_str(GROUP, None), group), (tensordict, root),
                            (tensordict._get_str("info", None), root["info"])):
            for key, value in entries.items():
                if key != "info":
                    td._set_str(key, value, validated=True, inplace=False, non_blocking=False)
        return tensordict

    def _restart(self, mask: np.ndarray, sight: np.ndarray | None) -> TensorDictBase:
        """Begin episodes in the masked envs that need one (see the module docstring), set their d from
        `sight` when given, and return every env's reset data."""
        n = self.vec.n_envs
        if not self._started:  # the first reset: every env starts, from the constructor's seed
            self.vec.reset()
            self._started = True
            self._begun(np.arange(n))
        else:
            stale = np.flatnonzero(mask & ~self._at_start)
            if stale.size:
                self._report(stale)
                self.vec.reset_envs(stale)
                self._begun(stale)
        if sight is not None:
            ids = np.flatnonzero(mask)
            self.vec.set_sight_range(sight[ids], ids)
            self._told[ids] = False
        self._won[:] = self._timeout[:] = False
        zeros = np.zeros(n, dtype=bool)
        return self._output(zeros, zeros, None)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        actions = tensordict.get((GROUP, "action"))
        if actions.ndim == 3:  # one-hot actions (n_envs, n_agents, n_actions), as some policies emit
            actions = actions.argmax(-1)
        acts = actions.detach().cpu().numpy().astype(np.int64, copy=False)
        if self.replace_unavailable:
            acts = self._playable(acts)
        rewards, terminated, infos = self.vec.step(acts)
        self._t_env += self.vec.n_envs
        self._ep_return += rewards
        self._at_start[:] = False
        done_ids = np.flatnonzero(terminated)
        self._won[:] = self._timeout[:] = False
        final = None
        if done_ids.size:
            final = {}
            for i in done_ids:
                info = infos[i]
                self._won[i] = bool(info.get("battle_won", False))
                self._timeout[i] = bool(info.get("episode_limit", False))
                final[i] = info
                if self.sight_controller is not None and self._told[i]:
                    ep = info["episode"]
                    self.sight_controller.update(ep["sight_range"], ep["return"])
            self._begun(done_ids)  # the VecEnv began their next episodes in this step
        return self._output(terminated & ~self._timeout, self._timeout, rewards, final)

    # ----- helpers ---------------------------------------------------------------------------------
    def _playable(self, acts: np.ndarray) -> np.ndarray:
        """Each unavailable (or out-of-range) action replaced by the agent's lowest available one, the
        gymnasium adapter's rule: the no-op where it is available, otherwise stop."""
        avail = self.vec.get_avail_actions()
        inside = (acts >= 0) & (acts < self.n_actions)
        ok = inside & (np.take_along_axis(avail, np.where(inside, acts, 0)[..., None], -1)[..., 0] > 0)
        return acts if ok.all() else np.where(ok, acts, avail.argmax(-1))

    def _reset_mask(self, tensordict: TensorDictBase | None) -> np.ndarray:
        n = self.vec.n_envs
        if tensordict is not None:
            for key in ("_reset", (GROUP, "_reset")):
                if key in tensordict.keys(True):
                    m = tensordict.get(key).detach().cpu().numpy().reshape(n, -1)
                    return m.any(axis=1)
        return np.ones(n, dtype=bool)

    def _begun(self, ids: np.ndarray) -> None:
        """Episodes began in these envs: their returns start at 0 and a controller chooses their d."""
        self._at_start[ids] = True
        self._ep_return[ids] = 0.0
        if self.sight_controller is not None:
            d = [self.sight_controller.select(self._t_env) for _ in ids]
            self.vec.set_sight_range(d, ids)
            self._told[ids] = True

    def _report(self, ids: np.ndarray) -> None:
        """Tell the controller the returns of episodes cut by a reset (those with at least one step)."""
        if self.sight_controller is None or not self._started:
            return
        d = self.vec.sight_range
        for i in ids:
            if self._told[i] and not self._at_start[i]:
                self.sight_controller.update(float(d[i]), float(self._ep_return[i]))

    def _output(self, term: np.ndarray, trunc: np.ndarray, reward: np.ndarray | None,
                final: dict | None = None) -> TensorDictBase:
        """Every env's data (a reset's without a reward), built unchecked: shapes and dtypes are the
        specs' by construction (`check_env_specs` in the tests), and TensorDict's checks of each entry
        cost more than the data. With `final` (envs that ended in this step), those envs show their
        episode's last data, and the first data of their next episode are kept for `maybe_reset`."""
        vec, n, a = self.vec, self.vec.n_envs, self.n_agents
        on_cpu = self.device is None or self.device.type == "cpu"
        dev = self.device if on_cpu else None  # built on the CPU, then moved once
        obs, state, avail = vec.get_obs(), vec.get_state(), vec.get_avail_actions()
        sight = vec.sight_range.astype(np.float32)
        self._next_start = None
        if final:  # a finished env's step shows its episode's last data; its reset shows the next episode's
            flags, root = torch.zeros((3, n, a, 1), dtype=torch.bool), torch.zeros((5, n, 1), dtype=torch.bool)
            self._next_start = (
                {"observation": torch.from_numpy(obs.astype(np.float32)),
                 "action_mask": torch.from_numpy(avail.astype(bool)),
                 "done": flags[0], "terminated": flags[1], "truncated": flags[2]},
                {"state": torch.from_numpy(state.astype(np.float32)), "done": root[0], "terminated": root[1],
                 "truncated": root[2], "info": {"battle_won": root[3, :, 0], "episode_limit": root[4, :, 0],
                                                "sight_range": torch.from_numpy(sight.copy())}})
            obs, state, avail = obs.copy(), state.copy(), avail.copy()
            for i, info in final.items():
                obs[i], state[i], avail[i] = info["final_obs"], info["final_state"], info["final_avail_actions"]
                sight[i] = info["episode"]["sight_range"]
        obs = torch.from_numpy(obs.astype(np.float32, copy=not final))  # a copy: the VecEnv keeps its arrays
        state = torch.from_numpy(state.astype(np.float32, copy=not final))
        mask = torch.from_numpy(avail.astype(bool))
        sight = torch.from_numpy(sight)
        self._mask_spec.update_mask(mask if on_cpu else mask.to(self.device))
        # numpy builds the small flag and reward arrays (one torch op each costs more than the copy)
        root = np.empty((5, n, 1), dtype=bool)  # done, terminated, truncated, battle_won, episode_limit
        root[1, :, 0], root[2, :, 0] = term, trunc
        root[0] = root[1] | root[2]
        root[3, :, 0], root[4, :, 0] = self._won, self._timeout
        flags = torch.from_numpy(np.repeat(root[:3, :, None], a, axis=2))  # (3, n, a, 1): each agent's copy
        root = torch.from_numpy(root)
        group = {"observation": obs, "action_mask": mask, "done": flags[0], "terminated": flags[1],
                 "truncated": flags[2]}
        if reward is not None:
            group["reward"] = torch.from_numpy(np.repeat(reward.astype(np.float32)[:, None, None], a, axis=1))
        info = {"battle_won": root[3, :, 0], "episode_limit": root[4, :, 0], "sight_range": sight}
        out = TensorDict._new_unsafe({
            GROUP: TensorDict._new_unsafe(group, batch_size=torch.Size((n, a)), device=dev),
            "state": state,
            "info": TensorDict._new_unsafe(info, batch_size=self.batch_size, device=dev),
            "done": root[0], "terminated": root[1], "truncated": root[2],
        }, batch_size=self.batch_size, device=dev)
        return out if on_cpu else out.to(self.device)

    # ----- the package's interface -----------------------------------------------------------------
    def set_sight_range(self, d: Any, env_ids: Sequence[int] | np.ndarray | None = None) -> None:
        """Set d for every env (one value or one per env) or for `env_ids`: from the next episode on, or
        for the episode about to start when called at a boundary (see `VecEnv.set_sight_range`). With a
        sight controller, those episodes play the given d and are not told to it."""
        self.vec.set_sight_range(d, env_ids)
        self._told[slice(None) if env_ids is None else np.asarray(env_ids, dtype=np.int64)] = False

    @property
    def sight_range(self) -> np.ndarray:
        """Each env's current sight range, shape (n_envs,)."""
        return self.vec.sight_range

    def get_env_info(self) -> dict:
        return self.vec.get_env_info()

    def render(self, env_id: int = 0, mode: str = "rgb_array") -> np.ndarray:
        return self.vec.render(env_id)

    def close(self, *, raise_if_closed: bool = True) -> None:
        if not self.vec._closed:
            self.vec.close()
        super().close(raise_if_closed=raise_if_closed)
