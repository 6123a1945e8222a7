"""Episode storage: `EpisodeRecorder` (the episodes in progress in each env of a VecEnv) and
`ReplayBuffer` (EPyMARL's buffer of whole episodes, sampled uniformly without replacement).

What is stored at every step is a set of named fields (`StepFields`): a learner's `STEP_FIELDS`, e.g.
observations and states, or entities and masks, plus the available actions; then actions, rewards
and terminals per transition. Arrays are preallocated per slot at `episode_limit + 1` steps. When the
env's state is the concatenation of its agents' observations (the paper's default), the state is not
stored (`derived_state`) but rebuilt from the observations at sampling time: half the memory.
"""
from __future__ import annotations

from typing import Any

import numpy as np
import torch

from smaclite_dsr.learners.batch import EpisodeBatch
from smaclite_dsr.train.config import available_memory, byte_size

StepFields = dict[str, tuple[tuple[int, ...], Any]]
"""name -> (shape of one env's value at one step, numpy dtype)."""


def fields_of(values: dict[str, np.ndarray]) -> StepFields:
    """The field spec of one step's values of a VecEnv (leading env axis dropped)."""
    return {name: (tuple(v.shape[1:]), v.dtype) for name, v in values.items()}


class EpisodeRecorder:
    """Per env, the current episode: the step fields and available actions at each step t, then
    action, reward and true terminal."""

    def __init__(self, n_envs: int, episode_limit: int, fields: StepFields, n_agents: int, n_actions: int):
        t1 = episode_limit + 1
        self.episode_limit = episode_limit
        self.fields = {name: np.zeros((n_envs, t1) + shape, dtype) for name, (shape, dtype) in fields.items()}
        self.avail = np.zeros((n_envs, t1, n_agents, n_actions), bool)
        self.actions = np.zeros((n_envs, episode_limit, n_agents), np.int64)
        self.reward = np.zeros((n_envs, episode_limit), np.float32)
        self.terminated = np.zeros((n_envs, episode_limit), np.float32)
        self.t = np.zeros(n_envs, np.int64)
        self._envs = np.arange(n_envs)

    def observe(self, values: dict[str, np.ndarray], avail: np.ndarray) -> None:
        """What every env shows before its next action."""
        if np.any(self.t >= self.episode_limit):
            raise RuntimeError(f"an episode ran past its episode_limit ({self.episode_limit}) without ending")
        for name, arr in self.fields.items():
            arr[self._envs, self.t] = values[name]
        self.avail[self._envs, self.t] = avail > 0

    def act(self, actions: np.ndarray, rewards: np.ndarray, terminal: np.ndarray) -> None:
        """The step every env took: actions, team rewards, true terminals (not timeouts)."""
        self.actions[self._envs, self.t] = actions
        self.reward[self._envs, self.t] = rewards
        self.terminated[self._envs, self.t] = terminal
        self.t += 1

    def finish(self, env: int, final: dict[str, np.ndarray], final_avail: np.ndarray) -> dict:
        """Close env's episode with its final values; returns views of its arrays (copy before reuse)."""
        n = int(self.t[env])
        for name, arr in self.fields.items():
            arr[env, n] = final[name]
        self.avail[env, n] = final_avail > 0
        return {**{name: arr[env, :n + 1] for name, arr in self.fields.items()},
                "avail": self.avail[env, :n + 1], "actions": self.actions[env, :n], "reward": self.reward[env, :n],
                "terminated": self.terminated[env, :n], "length": n}

    def restart(self, env_ids: np.ndarray | list[int]) -> None:
        self.t[np.asarray(env_ids, dtype=np.int64)] = 0


class ReplayBuffer:
    _TRANSITIONS = ("actions", "reward", "terminated")

    @staticmethod
    def episode_bytes(episode_limit: int, fields: StepFields, n_agents: int, n_actions: int) -> int:
        """The memory one slot (one episode) of the buffer takes."""
        t1 = episode_limit + 1
        steps = sum(int(np.prod(shape, dtype=np.int64)) * np.dtype(dtype).itemsize for shape, dtype in fields.values())
        return t1 * (steps + n_agents * n_actions) + episode_limit * (n_agents * 8 + 4 + 4) + 8

    def __init__(self, capacity: int, episode_limit: int, fields: StepFields, n_agents: int, n_actions: int,
                 derived_state: bool = False):
        per_episode = self.episode_bytes(episode_limit, fields, n_agents, n_actions)
        available = available_memory()
        if available is not None and capacity * per_episode > available:  # numpy would fail, or overcommit
            raise ValueError(f"buffer_size {capacity:,}: the replay buffer would take "
                             f"{byte_size(capacity * per_episode)} ({byte_size(per_episode)} an episode), over the "
                             f"{byte_size(available)} of memory available; at most {available // per_episode:,} fit")
        t1 = episode_limit + 1
        self.capacity = capacity
        self.derived_state = derived_state
        self.arrays = {name: np.zeros((capacity, t1) + shape, dtype) for name, (shape, dtype) in fields.items()}
        self.arrays["avail"] = np.zeros((capacity, t1, n_agents, n_actions), bool)
        self.arrays["actions"] = np.zeros((capacity, episode_limit, n_agents), np.int64)
        self.arrays["reward"] = np.zeros((capacity, episode_limit), np.float32)
        self.arrays["terminated"] = np.zeros((capacity, episode_limit), np.float32)
        self.length = np.zeros(capacity, np.int64)
        self.next = 0
        self.size = 0

    def __len__(self) -> int:
        return self.size

    def can_sample(self, batch_size: int) -> bool:
        return self.size >= batch_size

    def add(self, episode: dict) -> None:
        i, n = self.next, int(episode["length"])
        for name, arr in self.arrays.items():
            m = n if name in self._TRANSITIONS else n + 1
            arr[i, :m] = episode[name]
            arr[i, m:] = 0
        self.length[i] = n
        self.next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int, rng: np.random.Generator, device: torch.device | str = "cpu") -> EpisodeBatch:
        """`batch_size` distinct episodes, cut to the longest of them."""
        idx = np.sort(rng.choice(self.size, batch_size, replace=False))
        t = int(self.length[idx].max())

        device = torch.device(device)
        pin = device.type == "cuda"

        def to(x: np.ndarray) -> torch.Tensor:
            # to a GPU through pinned (page-locked) memory, without waiting for the copy
            tensor = torch.from_numpy(np.ascontiguousarray(x))
            return tensor.pin_memory().to(device, non_blocking=True) if pin else tensor

        cut = {name: arr[idx, :t] if name in self._TRANSITIONS else arr[idx, :t + 1]
               for name, arr in self.arrays.items()}
        if self.derived_state:
            cut["state"] = cut["obs"].reshape(batch_size, t + 1, -1)
        if "entity_mask" in cut:  # constant over an episode
            cut["entity_mask"] = cut["entity_mask"][:, 0]
        filled = (np.arange(t)[None, :] < self.length[idx][:, None]).astype(np.float32)
        return EpisodeBatch(**{name: to(x) for name, x in cut.items()}, filled=to(filled))

    # ----- checkpoints: only the filled slots ------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        n = self.size
        arrays = {name: arr[:n].copy() for name, arr in self.arrays.items()}
        arrays["length"] = self.length[:n].copy()
        return {"next": self.next, "size": n, "arrays": arrays}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        n = int(state["size"])
        if n > self.capacity:
            raise ValueError(f"saved buffer holds {n} episodes, more than this buffer's capacity {self.capacity}")
        for name, arr in state["arrays"].items():
            target = self.length if name == "length" else self.arrays.get(name)
            if target is None:
                raise ValueError(f"saved buffer has {name}, this buffer does not store it")
            if target.shape[1:] != arr.shape[1:]:
                raise ValueError(f"saved buffer array {name} has shape {arr.shape}, expected (*, {target.shape[1:]})")
            target[:n] = arr
        self.next, self.size = int(state["next"]), n
