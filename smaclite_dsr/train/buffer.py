"""Episode storage: `EpisodeRecorder` (the episodes in progress in each env of a VecEnv) and
`ReplayBuffer` (EPyMARL's buffer of whole episodes, sampled uniformly without replacement).

Arrays are preallocated per slot at `episode_limit + 1` steps (numpy allocates pages lazily, so an
unfilled buffer costs little). When the env's state is the concatenation of its agents' observations
(the paper's default), `store_state=False` keeps only the observations and rebuilds the state at
sampling time: half the memory on combat maps.
"""
from __future__ import annotations

from typing import Any

import numpy as np
import torch

from smaclite_dsr.learners import EpisodeBatch


class EpisodeRecorder:
    """Per env, the current episode: obs/state/avail at each step t, then action, reward, terminal."""

    def __init__(self, n_envs: int, episode_limit: int, n_agents: int, obs_dim: int, state_dim: int, n_actions: int,
                 store_state: bool = True):
        t1 = episode_limit + 1
        self.episode_limit = episode_limit
        self.obs = np.zeros((n_envs, t1, n_agents, obs_dim), np.float32)
        self.state = np.zeros((n_envs, t1, state_dim), np.float32) if store_state else None
        self.avail = np.zeros((n_envs, t1, n_agents, n_actions), bool)
        self.actions = np.zeros((n_envs, episode_limit, n_agents), np.int64)
        self.reward = np.zeros((n_envs, episode_limit), np.float32)
        self.terminated = np.zeros((n_envs, episode_limit), np.float32)
        self.t = np.zeros(n_envs, np.int64)
        self._envs = np.arange(n_envs)

    def observe(self, obs: np.ndarray, state: np.ndarray, avail: np.ndarray) -> None:
        """What every env shows before its next action."""
        if np.any(self.t >= self.episode_limit):
            raise RuntimeError(f"an episode ran past its episode_limit ({self.episode_limit}) without ending")
        self.obs[self._envs, self.t] = obs
        if self.state is not None:
            self.state[self._envs, self.t] = state
        self.avail[self._envs, self.t] = avail > 0

    def act(self, actions: np.ndarray, rewards: np.ndarray, terminal: np.ndarray) -> None:
        """The step every env took: actions, team rewards, true terminals (not timeouts)."""
        self.actions[self._envs, self.t] = actions
        self.reward[self._envs, self.t] = rewards
        self.terminated[self._envs, self.t] = terminal
        self.t += 1

    def finish(self, env: int, final_obs: np.ndarray, final_state: np.ndarray, final_avail: np.ndarray) -> dict:
        """Close env's episode with its final observation; returns views of its arrays (copy before reuse)."""
        n = int(self.t[env])
        self.obs[env, n] = final_obs
        if self.state is not None:
            self.state[env, n] = final_state
        self.avail[env, n] = final_avail > 0
        return {
            "obs": self.obs[env, :n + 1], "state": None if self.state is None else self.state[env, :n + 1],
            "avail": self.avail[env, :n + 1], "actions": self.actions[env, :n], "reward": self.reward[env, :n],
            "terminated": self.terminated[env, :n], "length": n,
        }

    def restart(self, env_ids: np.ndarray | list[int]) -> None:
        self.t[np.asarray(env_ids, dtype=np.int64)] = 0


class ReplayBuffer:
    def __init__(self, capacity: int, episode_limit: int, n_agents: int, obs_dim: int, state_dim: int,
                 n_actions: int, store_state: bool = True):
        t1 = episode_limit + 1
        self.capacity = capacity
        self.n_agents, self.state_dim = n_agents, state_dim
        self.obs = np.zeros((capacity, t1, n_agents, obs_dim), np.float32)
        self.state = np.zeros((capacity, t1, state_dim), np.float32) if store_state else None
        self.avail = np.zeros((capacity, t1, n_agents, n_actions), bool)
        self.actions = np.zeros((capacity, episode_limit, n_agents), np.int64)
        self.reward = np.zeros((capacity, episode_limit), np.float32)
        self.terminated = np.zeros((capacity, episode_limit), np.float32)
        self.length = np.zeros(capacity, np.int64)
        self.next = 0
        self.size = 0

    def __len__(self) -> int:
        return self.size

    def can_sample(self, batch_size: int) -> bool:
        return self.size >= batch_size

    def add(self, episode: dict) -> None:
        i, n = self.next, int(episode["length"])
        self.obs[i, :n + 1] = episode["obs"]
        self.obs[i, n + 1:] = 0
        if self.state is not None:
            self.state[i, :n + 1] = episode["state"]
            self.state[i, n + 1:] = 0
        self.avail[i, :n + 1] = episode["avail"]
        self.avail[i, n + 1:] = False
        for name in ("actions", "reward", "terminated"):
            arr = getattr(self, name)
            arr[i, :n] = episode[name]
            arr[i, n:] = 0
        self.length[i] = n
        self.next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int, rng: np.random.Generator, device: torch.device | str = "cpu") -> EpisodeBatch:
        """`batch_size` distinct episodes, cut to the longest of them."""
        idx = np.sort(rng.choice(self.size, batch_size, replace=False))
        t = int(self.length[idx].max())
        obs = self.obs[idx, :t + 1]
        if self.state is not None:
            state = self.state[idx, :t + 1]
        else:
            state = obs.reshape(batch_size, t + 1, -1)

        def to(x: np.ndarray) -> torch.Tensor:
            return torch.from_numpy(np.ascontiguousarray(x)).to(device)

        filled = (np.arange(t)[None, :] < self.length[idx][:, None]).astype(np.float32)
        return EpisodeBatch(obs=to(obs), state=to(state), avail=to(self.avail[idx, :t + 1]),
                            actions=to(self.actions[idx, :t]), reward=to(self.reward[idx, :t]),
                            terminated=to(self.terminated[idx, :t]), filled=to(filled))

    # ----- checkpoints: only the filled slots ------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        n = self.size
        arrays = {name: getattr(self, name)[:n].copy() for name in ("obs", "avail", "actions", "reward", "terminated",
                                                                  "length")}
        if self.state is not None:
            arrays["state"] = self.state[:n].copy()
        return {"next": self.next, "size": n, "arrays": arrays}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        n = int(state["size"])
        if n > self.capacity:
            raise ValueError(f"saved buffer holds {n} episodes, more than this buffer's capacity {self.capacity}")
        for name, arr in state["arrays"].items():
            target = getattr(self, name)
            if target is None or target.shape[1:] != arr.shape[1:]:
                raise ValueError(f"saved buffer array {name} has shape {arr.shape}, expected (*, {target.shape[1:]})"
                                 if target is not None else f"saved buffer has {name}, this buffer does not store it")
            target[:n] = arr
        self.next, self.size = int(state["next"]), n
