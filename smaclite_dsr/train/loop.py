"""The training loop: collect episodes on a VecEnv under a sight controller, store, learn, test, log,
checkpoint. It uses the VecEnv interface only and knows one thing about DSR: it asks the controller
for each episode's d when the episode starts and tells it the return when it ends.

    every step      observe -> act (one network call for all agents of all envs) -> env.step -> record
    episode ends    buffer <- episode; controller.update(d, return); learner update per `parallel_envs`
                    episodes; test / log / checkpoint when due; controller.select() -> new d

`runner: parallel` (EPyMARL's parallel runner, for the on-policy PPO learners) plays rounds instead:
every env starts an episode, each with its own d from the controller; the envs step in lock-step
until every episode has ended; then the learner updates on that batch, test / log / checkpoint when
due, and the next round. An env whose episode has ended keeps stepping with the others (a VecEnv
steps all its envs), but those steps are neither recorded nor counted.
    checkpoint      model + resume files; then every env restarts from a seed derived from the
                    checkpoint index ("segment"), so a resumed run continues exactly as an
                    uninterrupted one (episodes still in flight in other envs are dropped)

`overlap_collection` (parallel runner, off by default): the rounds are played in a second process
(`collector`), each started before the update on the previous one, so that both cores work on one
run; each round is then played by the policy from one update earlier.

Randomness (one seeding block, `Run._setup`): torch from the seed; one numpy generator for
exploration and buffer sampling (with `overlap_collection`, the collector's exploration from (seed,
segment)); env episodes from (seed, segment); test points from (seed, test index).
"""
from __future__ import annotations

import contextlib
import dataclasses
import math
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import torch

from smaclite_dsr.envs import make_vec_env
from smaclite_dsr.scenario import scenario_label
from smaclite_dsr.sight import AgentGroups, check_ranges
from smaclite_dsr.train import checkpoint, files
from smaclite_dsr.train.buffer import EpisodeRecorder, ReplayBuffer, fields_of
from smaclite_dsr.train.collector import CollectorProcess
from smaclite_dsr.train.config import TrainConfig, write_run_config
from smaclite_dsr.train.counters import Counters, Summaries, range_counts, stat_label
from smaclite_dsr.train.evaluation import run_test_episodes
from smaclite_dsr.train.logger import RunLogger, read_metrics
from smaclite_dsr.train.policy import Policy
from smaclite_dsr.train.progress import Progress
from smaclite_dsr.train.rollout import finished_episode, make_envs, play_step, step_values
from smaclite_dsr.train.run_lock import RunLock
from smaclite_dsr.train.seeding import COLLECT, EXPLORE, SEGMENT, SIGHT, TEST, TEST_GEN, derive_seed


def resolve_sight(cfg: TrainConfig) -> TrainConfig:
    """Fill in the scenario's default range for a bare fixed spec (so the config names its d), and
    reject a range set the env cannot serve (a d above its maximum) before anything else happens."""
    env = make_vec_env(cfg.scenario, 1, **cfg.env_args)
    d, max_range = float(env.sight_range[0]), float(env.max_sight_range)
    spec = cfg.sight.resolved(d)
    try:
        check_ranges(spec.ranges, servable=max_range, scenario=scenario_label(cfg.scenario))
        if spec.per_type:
            env.reset(seed=0)
            AgentGroups(tuple(spec.groups), env.unit_type_names, env.n_agents,
                        scenario_label(cfg.scenario)).of(env.agent_type_ids())
    except ValueError as exc:
        raise ValueError(f"cannot use the sight ranges {','.join(f'{r:g}' for r in spec.ranges)}: {exc}") from None
    finally:
        env.close()
    return dataclasses.replace(cfg, sight=spec)


class Run:
    def __init__(self, cfg: TrainConfig, run_dir: str | Path, resume: bool = False, tensorboard: bool = True):
        if not cfg.sight.ranges:
            raise ValueError("resolve the sight spec first (resolve_sight)")
        self.cfg, self.run_dir = cfg, Path(run_dir)
        torch.set_num_threads(cfg.torch_threads)
        if cfg.device.startswith("cuda") and not torch.cuda.is_available():
            raise ValueError(f"device {cfg.device!r} asked for, but torch sees no CUDA device")
        self.device = torch.device(cfg.device)
        made = files.first_missing(self.run_dir)
        self.lock = RunLock(self.run_dir).acquire()  # one writer per run folder
        try:
            self._setup(resume, tensorboard)
        except BaseException:
            if getattr(self, "collector", None) is not None:
                self.collector.close()
            if getattr(self, "logger", None) is not None:
                with contextlib.suppress(OSError):  # the start's own error is the one to report
                    self.logger.close()
            self.lock.release()
            files.remove_empty_folders(self.run_dir, made)  # a failed start leaves no empty run folder
            raise

    def _setup(self, resume: bool, tensorboard: bool) -> None:
        cfg = self.cfg

        # ----- seeding: the only place randomness is set up -----
        torch.manual_seed(cfg.seed)
        self.rng = np.random.default_rng(derive_seed(cfg.seed, EXPLORE))

        self.env = make_envs(cfg, cfg.parallel_envs, seed=derive_seed(cfg.seed, SEGMENT, 0))
        self.test_env = make_envs(cfg, min(cfg.test_parallel_envs, cfg.test_episodes), seed=derive_seed(cfg.seed, TEST))
        self.gen_env = None
        if cfg.test_generalisation:
            if "split" not in type(self.env).OPTIONS:
                raise ValueError(f"test_generalisation: {scenario_label(cfg.scenario)} is not a dynamic-team map "
                                 "(only those have test_sizes to generalise to)")
            self.gen_env = make_envs(cfg, min(cfg.test_parallel_envs, cfg.test_episodes),
                                     seed=derive_seed(cfg.seed, TEST_GEN), split="test")
        info = self.env.get_env_info()
        self.n_envs = self.env.n_envs
        obs, state = self.env.reset()
        self.policy = Policy.build(cfg, self.env, self.device, seed=derive_seed(cfg.seed, SIGHT))
        self.learner, self.controller, self.groups = self.policy.learner, self.policy.controller, self.policy.groups
        # the paper's default state is the concatenated observations: store them once
        self.state_from_obs = state.shape[-1] == obs[0].size and np.array_equal(state, obs.reshape(len(obs), -1))
        self.fields = tuple(n for n in self.learner.STEP_FIELDS if not (n == "state" and self.state_from_obs))
        spec = fields_of(step_values(self.env, self.fields))
        dims = (info["episode_limit"], spec, info["n_agents"], info["n_actions"])
        self.recorder = EpisodeRecorder(self.n_envs, *dims)
        self.buffer = ReplayBuffer(cfg.algo.buffer_size, *dims,
                                   derived_state=self.state_from_obs and "state" in self.learner.STEP_FIELDS)
        self.collector = None
        if cfg.overlap_collection:
            if self.groups is not None:
                raise ValueError("overlap_collection: per-type sight ranges are not supported (the collector "
                                 "process sets one range per env)")
            warnings.warn("overlap_collection: each round is played one update behind; in this package's check "
                          "(docs/results/overlap-check) MAPPO learned less with it than synchronously", stacklevel=3)
            self.collector = CollectorProcess(cfg, self.fields)
        self.counters = Counters(next_log=cfg.log_interval, next_save=cfg.save_interval)
        self.summaries = Summaries()
        self.last_test: dict[str, Any] = {}

        purge = None
        if resume:
            state = checkpoint.load_resume(self.run_dir, self.device)
            checkpoint.check_belongs(state, checkpoint.newest_resume(self.run_dir), cfg, self.learner.state_dict())
            self.learner.load_state_dict(state["learner"])
            self.controller.load_state_dict(state["controller"])
            self.counters = Counters(**state["counters"])
            self.summaries = Summaries(**state["summaries"])
            self.last_test = state["last_test"]
            if "buffer" in state:
                self.buffer.load_state_dict(state["buffer"])
            checkpoint.set_rng_state(self.rng, state["rng"])
            purge = self.counters.t_env + 1
        files.make_dirs(self.run_dir)
        write_run_config(cfg, self.run_dir)  # on resume: the same, unless t_max was extended
        self.logger = RunLogger(self.run_dir, purge_step=purge, tensorboard=tensorboard)
        self.start_segment()

    # ----- episodes --------------------------------------------------------------------------------
    def start_segment(self) -> None:
        """Every env starts a new episode from a seed derived from the segment index."""
        c = self.counters
        self.env.reset(seed=derive_seed(self.cfg.seed, SEGMENT, c.segments))
        if self.collector is not None:
            self.collector.reset(derive_seed(self.cfg.seed, SEGMENT, c.segments),
                                 derive_seed(self.cfg.seed, COLLECT, c.segments))
        c.segments += 1
        ids = np.arange(self.n_envs)
        self.recorder.restart(ids)
        self.acting = self.learner.start_acting(self.n_envs)
        self.choice: list = [None] * self.n_envs
        """Each env's episode's choice: a range, or per-type DSR's tuple of ranges (one per group)."""
        self.sight = np.zeros(self.n_envs)
        """Each env's episode's mean range over its agents (its range when shared)."""
        self.area = np.zeros(self.n_envs)
        """... and mean squared range (the area sensed, up to pi)."""
        self.choose_sight(ids)

    def choose_sight(self, env_ids: np.ndarray) -> None:
        for i in env_ids:
            self.choice[i] = self.controller.select(self.counters.t_env)
        ids = np.asarray(env_ids, dtype=np.int64)
        if self.groups is None:
            self.sight[ids] = [self.choice[i] for i in ids]
            self.area[ids] = self.sight[ids] ** 2
            self.env.set_sight_range(self.sight[ids], ids)
            return
        ranges = self.groups.apply(self.env, [self.choice[i] for i in ids], ids, fill=self.cfg.sight.largest)
        present = self.env.agent_type_ids()[ids] >= 0
        n = np.maximum(present.sum(axis=1), 1)
        self.sight[ids] = (ranges * present).sum(axis=1) / n
        self.area[ids] = (ranges ** 2 * present).sum(axis=1) / n

    def start_round(self) -> None:
        """Parallel runner: every env starts a new episode (from its own generator: no reseeding)."""
        self.env.reset()
        ids = np.arange(self.n_envs)
        self.recorder.restart(ids)
        self.learner.reset_acting(self.acting, ids)
        self.choose_sight(ids)

    def end_episode(self, i: int, ep: dict, record: dict) -> None:
        """Env i's episode ended: `ep` its summary (return, length, ...), `record` its steps."""
        self.buffer.add(record)
        self.controller.update(self.choice[i], ep["return"])
        c, s = self.counters, self.summaries
        c.episodes += 1
        c.episodes_since_update += 1
        s.returns.append(ep["return"])
        s.lengths.append(ep["length"])
        s.sights.append(float(self.sight[i]))
        s.areas.append(float(self.area[i]))
        if self.groups is not None:
            s.choices.append([float(d) for d in self.choice[i]])
        if "battle_won" in ep:
            s.wins.append(bool(ep["battle_won"]))
        record = {"train/return": ep["return"], "train/ep_length": ep["length"], "sight/range": float(self.sight[i]),
                  "sight/area": float(self.area[i])}
        if self.groups is not None:
            record.update({f"sight/range_{g}": float(d) for g, d in zip(self.groups.groups, self.choice[i])})
        self.logger.scalars(record, c.t_env)

    # ----- learning, testing, logging, saving ------------------------------------------------------
    def learn(self) -> None:
        c = self.counters
        due, c.episodes_since_update = divmod(c.episodes_since_update, self.n_envs)
        if not self.buffer.can_sample(self.cfg.algo.batch_size):
            return
        for _ in range(due * self.learner.training_iters):
            batch = self.buffer.sample(self.cfg.algo.batch_size, self.rng, self.device)
            self.summaries.losses.append(self.learner.train(batch, c.episodes))
            c.updates += 1

    def test(self) -> dict[str, Any]:
        c = self.counters
        ranges = self.policy.eval_ranges()
        result = run_test_episodes(self.learner, self.test_env, self.cfg.test_episodes, self.policy.eval_sight(),
                                   derive_seed(self.cfg.seed, TEST, c.tests))
        c.tests += 1
        c.last_test_step = c.t_env
        record = {"test/return_mean": result["return_mean"], "test/return_std": result["return_std"],
                  "test/ep_length_mean": result["ep_length_mean"]}
        if "win_rate" in result:
            record["test/win_rate"] = result["win_rate"]
        if self.gen_env is not None:  # the same policy and ranges on the scenario's test_sizes (CAMA's test)
            gen = run_test_episodes(self.learner, self.gen_env, self.cfg.test_episodes, self.policy.eval_sight(),
                                    derive_seed(self.cfg.seed, TEST_GEN, c.tests - 1))
            record["test/gen_return_mean"] = gen["return_mean"]
            if "win_rate" in gen:
                record["test/gen_win_rate"] = gen["win_rate"]
        if isinstance(ranges, dict):
            record.update({f"sight/eval_range_{g}": d for g, d in ranges.items()})
        else:
            record["sight/eval_range"] = ranges
        record.update({"train/episodes": c.episodes,
                       "sight/stats": {stat_label(k): [m if math.isfinite(m) else None, n]
                                       for k, (m, n) in self.controller.stats().items()}})
        self.logger.test_point(c.t_env, record)
        self.last_test = record
        return record

    def log_summaries(self, elapsed_steps: int, elapsed_s: float) -> None:
        c, s, log = self.counters, self.summaries, self.logger
        t = c.t_env
        if s.returns:
            log.scalar("train/return_mean", float(np.mean(s.returns)), t)
            log.scalar("train/ep_length_mean", float(np.mean(s.lengths)), t)
        if s.wins:
            log.scalar("train/win_rate", float(np.mean(s.wins)), t)
        log.scalar("train/epsilon", self.learner.epsilon(t), t)
        log.scalar("train/episodes", c.episodes, t)
        if elapsed_s > 0:
            log.scalar("train/steps_per_sec", elapsed_steps / elapsed_s, t)
        if s.sights:
            log.histogram("sight/range_hist", s.sights, t)
        for key, (mean, count) in self.controller.stats().items():
            label = key if isinstance(key, str) else f"d{key:g}"
            log.scalar(f"sight/mean_{label}", mean, t)
            log.scalar(f"sight/count_{label}", count, t)
        if s.losses:
            for key in s.losses[0]:
                log.scalar(f"losses/{key}", float(np.mean([x[key] for x in s.losses])), t)
        if s.sights:
            log.sight_interval(t, self.sight_interval())
        self.summaries = Summaries()
        log.flush()

    def sight_interval(self) -> dict[str, Any]:
        """The ranges chosen since the last log line, as counts (the run's compact record of its
        choices, `sight.jsonl`), with the controller's evaluation range now."""
        s = self.summaries
        area = np.mean(s.areas) if s.areas else np.mean(s.sights) ** 2
        record: dict[str, Any] = {"episodes": len(s.sights), "mean_range": round(float(np.mean(s.sights)), 4),
                                  "mean_area": round(float(area), 3)}
        if self.groups is None:
            record["ranges"] = range_counts(s.sights)
        else:
            per_group = np.asarray(s.choices, dtype=np.float64).reshape(len(s.choices), len(self.groups.groups))
            record["groups"] = {g: range_counts(per_group[:, k]) for k, g in enumerate(self.groups.groups)}
        record["eval_range"] = self.policy.eval_ranges()
        return record

    def save(self) -> Path:
        c = self.counters
        model = {"learner": self.learner.state_dict(), "controller": self.controller.state_dict(),
                 "run": checkpoint.run_identity(self.cfg)}
        resume = {**model, "counters": dataclasses.asdict(c), "summaries": dataclasses.asdict(self.summaries),
                  "last_test": self.last_test, "rng": checkpoint.rng_state(self.rng)}
        buffer = self.buffer.state_dict() if self.cfg.save_buffer else None
        path = checkpoint.save(self.run_dir, c.t_env, model, resume, buffer, self.cfg.keep_checkpoints)
        self.logger.flush()
        return path

    def status(self) -> str:
        t = self.last_test
        if "test/win_rate" in t:
            head = f"test win {t['test/win_rate']:.2f}"
        elif t:
            head = f"test return {t['test/return_mean']:.3f}"
        else:
            head = "test -"
        d = (f"d={self.sight[0]:g}" if self.groups is None else
             "d=" + ",".join(f"{g}:{x:g}" for g, x in zip(self.groups.groups, self.choice[0])))
        return f"{head} | {d} | eps {self.learner.epsilon(self.counters.t_env):.2f}"

    # ----- the loop --------------------------------------------------------------------------------
    def step(self, recording: np.ndarray | None = None) -> np.ndarray:
        """One step of every env; returns the envs whose episode ended. With `recording` (parallel
        runner), only those envs' steps are counted and only their episodes are ended."""
        learner, recorder, c = self.learner, self.recorder, self.counters
        terminated, infos = play_step(self.env, learner, recorder, self.acting, self.fields, c.t_env, self.rng,
                                      self.cfg.timeout_as_terminal)
        c.t_env += self.n_envs if recording is None else int(recording.sum())
        done = np.flatnonzero(terminated)
        for i in done:
            if recording is None or recording[i]:
                self.end_episode(int(i), infos[i]["episode"], finished_episode(recorder, self.fields, int(i), infos[i]))
        learner.reset_acting(self.acting, done)
        recorder.restart(done)
        return done

    def after_episodes(self, done: np.ndarray) -> None:
        """Episodes ended in envs `done`: learn, test, log and save when due, then start what comes next."""
        cfg, c = self.cfg, self.counters
        self.learn()
        if c.t_env >= c.next_test:
            self.test()
            c.next_test = (c.t_env // cfg.test_interval + 1) * cfg.test_interval
        if c.t_env >= c.next_log:
            now = time.perf_counter()
            self.log_summaries(c.t_env - self.log_steps0, now - self.log_t0)
            self.log_t0, self.log_steps0 = now, c.t_env
            c.next_log = (c.t_env // cfg.log_interval + 1) * cfg.log_interval
        if c.t_env >= c.next_save:
            c.next_save = (c.t_env // cfg.save_interval + 1) * cfg.save_interval
            self.save()
            self.start_segment()
        elif cfg.runner == "parallel" and self.collector is None:
            self.start_round()
        else:
            self.choose_sight(done)

    def acting_weights(self) -> dict[str, Any]:
        """What the collector process needs to act: a copy of the acting network's weights, as numpy
        arrays (a torch tensor sent through a pipe travels as shared memory, which the next update
        would then change under the collector's feet)."""
        return {"agent": {k: v.detach().cpu().numpy().copy() for k, v in self.learner.agent.state_dict().items()}}

    def overlapped_round(self) -> None:
        """`overlap_collection`: take the round in flight (or play one now), start the next one with the
        weights from before this round's update, unless a checkpoint or the end comes first, then learn."""
        cfg, c, collector = self.cfg, self.counters, self.collector
        if not collector.in_flight:
            collector.start_round(self.acting_weights(), self.sight, c.t_env)
        episodes, steps = collector.result()
        c.t_env += steps
        for i, ep, record in episodes:
            self.end_episode(i, ep, record)
        if c.t_env < min(cfg.t_max, c.next_save):
            self.choose_sight(np.arange(self.n_envs))
            collector.start_round(self.acting_weights(), self.sight, c.t_env)
        self.after_episodes(np.arange(self.n_envs))

    def train(self, progress: bool = True) -> dict[str, Any]:
        cfg, c = self.cfg, self.counters
        bar = Progress(cfg.t_max, start=c.t_env, enabled=progress)
        self.log_t0, self.log_steps0 = time.perf_counter(), c.t_env
        try:  # the progress line ends even if the run fails (a full disk): its error gets a line of its own
            while c.t_env < cfg.t_max:
                if self.collector is not None:
                    self.overlapped_round()
                    bar.update(c.t_env, self.status())
                elif cfg.runner == "parallel":  # a round: every env's episode, in lock-step until all have ended
                    recording = np.ones(self.n_envs, dtype=bool)
                    while recording.any():
                        recording[self.step(recording)] = False
                        bar.update(c.t_env, self.status())
                    self.after_episodes(np.arange(self.n_envs))
                else:
                    done = self.step()
                    if done.size:
                        self.after_episodes(done)
                    bar.update(c.t_env, self.status())
                if c.updates:  # learning has begun: from here the pace is the run's (see train.progress)
                    bar.steady(c.t_env)
            if c.last_test_step != c.t_env:
                self.test()
            if c.t_env > self.log_steps0:  # the steps since the last summary, if any (each step is logged once)
                self.log_summaries(c.t_env - self.log_steps0, time.perf_counter() - self.log_t0)
            self.save()
            bar.update(c.t_env, self.status(), force=True)
        finally:
            bar.close()
        return dict(self.last_test)

    def close(self, after_error: bool = False) -> None:
        """Release everything; `after_error`: the run is ending on an error, so a failure to flush the
        logs (the same full disk) is not raised over it."""
        try:
            if self.collector is not None:
                self.collector.close()
            try:
                self.logger.close()
            except files.RunWriteError:
                if not after_error:
                    raise
            self.env.close()
            self.test_env.close()
            if self.gen_env is not None:
                self.gen_env.close()
        finally:
            self.lock.release()


def finished_step(run_dir: str | Path, t_max: int) -> int | None:
    """The step of the run's last checkpoint when that reaches `t_max` (the run is finished), else None."""
    try:
        latest = checkpoint.latest_model(run_dir)
    except FileNotFoundError:
        return None
    step = int(checkpoint.MODEL_RE.search(latest.name).group(1))
    return step if step >= t_max else None


def train(cfg: TrainConfig, run_dir: str | Path, resume: bool = False, progress: bool = True,
          tensorboard: bool = True) -> dict[str, Any]:
    """Train (or continue) the run in `run_dir`; returns the last test point. Resuming a finished run
    (its last checkpoint at t_max or beyond) changes nothing and returns its last test point."""
    if resume and finished_step(run_dir, cfg.t_max) is not None:
        points = read_metrics(run_dir)
        return {k: v for k, v in points[-1].items() if k != "step"} if points else {}
    run = Run(cfg, run_dir, resume=resume, tensorboard=tensorboard)
    try:
        result = run.train(progress=progress)
    except BaseException:
        run.close(after_error=True)
        raise
    run.close()
    return result
