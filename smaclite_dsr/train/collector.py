"""`CollectorProcess`, which plays the parallel runner's rounds in a second process so that the next
round is collected while the learner updates on the last one (`overlap_collection`).

Why a process: a thread beside the update overlaps nothing on CPU, because both halves spend most of
their time holding Python's global lock (`benchmarks/bench_overlap.py`). What it costs: a one-update
lag. Round k+1 is played by the policy from before the update on round k (the weights are sent when
the round starts), where the synchronous loop plays it after that update. The sight controller does
not lag: the ranges of round k+1 are chosen after round k's returns are in. At a checkpoint no round
is in flight: the loop waits, saves, and every env restarts from the segment's seed, as in the
synchronous loop, so a resumed run continues exactly as the uninterrupted one.
"""
from __future__ import annotations

import multiprocessing
import traceback
from typing import Any

import numpy as np
import torch

from smaclite_dsr.learners.registry import LEARNERS
from smaclite_dsr.train.buffer import EpisodeRecorder, fields_of
from smaclite_dsr.train.rollout import finished_episode, make_envs, play_step, step_values


def _serve(conn: Any, cfg: Any, fields: tuple[str, ...]) -> None:
    """The collector's side: builds its own envs and acting network, then plays rounds on request."""

    try:
        torch.set_num_threads(1)
        env = make_envs(cfg, cfg.parallel_envs, seed=0)
        env.reset(seed=0)  # the step fields' shapes (every segment resets again from its own seed)
        info = env.get_env_info()
        learner = LEARNERS[cfg.learner].cls.from_env_info(cfg.algo, info, torch.device("cpu"), cfg.precision)
        recorder = EpisodeRecorder(env.n_envs, info["episode_limit"], fields_of(step_values(env, fields)),
                                   info["n_agents"], info["n_actions"])
        ids = np.arange(env.n_envs)
        acting, rng, fresh = None, None, False
        conn.send(("ready", None))
        while True:
            command, args = conn.recv()
            if command == "close":
                return
            if command == "reset":  # a new segment: every env restarts from the segment's seed
                seed, rng_seed = args
                env.reset(seed=seed)
                recorder.restart(ids)
                acting = learner.start_acting(env.n_envs)
                rng, fresh = np.random.default_rng(rng_seed), True
                conn.send(("ok", None))
                continue
            weights, ranges, t_env = args  # "round"; weights as numpy arrays (see Run.acting_weights)
            learner.load_state_dict({net: {k: torch.from_numpy(v) for k, v in params.items()}
                                     for net, params in weights.items()}, agent_only=True)
            if not fresh:  # the parallel runner's next round (a segment's first round starts from its reset)
                env.reset()
                recorder.restart(ids)
                learner.reset_acting(acting, ids)
            fresh = False
            env.set_sight_range(np.asarray(ranges, dtype=np.float64), ids)
            recording = np.ones(env.n_envs, dtype=bool)
            episodes, steps = [], 0
            while recording.any():
                terminated, infos = play_step(env, learner, recorder, acting, fields, t_env + steps, rng,
                                              cfg.timeout_as_terminal)
                steps += int(recording.sum())
                done = np.flatnonzero(terminated)
                for i in done:
                    if recording[i]:
                        record = {k: np.array(v) if isinstance(v, np.ndarray) else v
                                  for k, v in finished_episode(recorder, fields, int(i), infos[i]).items()}
                        episodes.append((int(i), infos[i]["episode"], record))
                learner.reset_acting(acting, done)
                recorder.restart(done)
                recording[done] = False
            conn.send(("round", (episodes, steps)))
    except BaseException:  # noqa: BLE001 - reported to the training process, which raises it
        conn.send(("error", traceback.format_exc()))


class CollectorProcess:
    """The parallel runner's envs and acting network in a child process (`overlap_collection`)."""

    def __init__(self, cfg: Any, fields: tuple[str, ...]):
        context = multiprocessing.get_context("spawn")
        self.conn, child = context.Pipe()
        self.process = context.Process(target=_serve, args=(child, cfg, fields), daemon=True,
                                       name="smaclite-collector")
        self.process.start()
        child.close()
        self.in_flight = False
        self._receive("ready")

    def _receive(self, expected: str) -> Any:
        try:
            kind, payload = self.conn.recv()
        except EOFError:
            raise RuntimeError(f"the collector process died (exit code {self.process.exitcode}); a script that "
                               "starts training with overlap_collection must do so under `if __name__ == "
                               "'__main__':` (the collector is a spawned process, which imports the script)") from None
        if kind == "error":
            raise RuntimeError(f"the collector process failed:\n{payload}")
        if kind != expected:
            raise RuntimeError(f"collector protocol: expected {expected!r}, got {kind!r}")
        return payload

    def reset(self, seed: int, rng_seed: int) -> None:
        if self.in_flight:
            raise RuntimeError("a round is still in flight; take its result first")
        self.conn.send(("reset", (seed, rng_seed)))
        self._receive("ok")

    def start_round(self, weights: dict, ranges: np.ndarray, t_env: int) -> None:
        """Start playing one episode in every env with these acting weights and per-env ranges."""
        if self.in_flight:
            raise RuntimeError("a round is already in flight")
        self.conn.send(("round", (weights, np.asarray(ranges, dtype=np.float64).copy(), t_env)))
        self.in_flight = True

    def result(self) -> tuple[list[tuple[int, dict, dict]], int]:
        """Wait for the round: ([(env, episode info, episode record), ...] in the order they ended, steps)."""
        if not self.in_flight:
            raise RuntimeError("no round in flight")
        self.in_flight = False
        return self._receive("round")

    def close(self) -> None:
        if self.process.is_alive():
            try:
                if self.in_flight:
                    self.result()
                self.conn.send(("close", None))
            except (OSError, RuntimeError, EOFError):
                pass
            self.process.join(timeout=10)
            if self.process.is_alive():
                self.process.kill()
        self.conn.close()
