"""A reference implementation beside this package's learners: pymarlzooplus 1.1.0 (EPyMARL extended, the
same `q_learner`, `ppo_learner`, `gymma` and sacred configs), in a virtual environment of its own. The
package never imports it; this script runs it as a user of both would.

    python benchmarks/reference/reference.py setup
        makes the venv (default ~/.cache/smaclite-dsr/reference-venv, or $SMACLITE_REFERENCE_VENV):
        about 10 minutes (1 of CPU, the rest downloads) and 1.5 GB here
    python benchmarks/reference/reference.py keys lbf-8x8-2p-2f-coop qmix [--set KEY=VALUE ...]
        prints every setting of this package's run and the reference key it maps to, and those it
        cannot map
    python benchmarks/reference/reference.py run lbf-8x8-2p-2f-coop qmix --seed 0 --t-max 1000000 \\
            --set env_args.avail_actions=all --out ~/smaclite-runs/learner-fidelity
        trains the reference on lbforaging's own id for that scenario with the mapped config, and writes
        the run's record (config.yaml, metrics.jsonl, done.json) to
        OUT/<scenario>/pymarlzooplus-<trainer>+sight=<d>/seed<k>, beside this package's runs, so that
        `smaclite-train report OUT` compares the two
    python benchmarks/reference/reference.py bench lbf-8x8-2p-2f-coop qmix --steps 20000 \\
            --set env_args.avail_actions=all --set timeout_as_terminal=true --out /tmp/ref-bench
        env steps per second of ours and the reference on the same config, started together, one core each
    python benchmarks/reference/reference.py record lbf-8x8-2p-2f-coop qmix --seed 0 --t-max 1000000 ...
        the record of such a run in progress or stopped (its test points so far; the reference saves
        no replay buffer, so a stopped run cannot continue exactly and is rerun)

The venv's pins, and why: torch==2.13.0 (the CPU build of this project; pymarlzooplus asks for any
torch); numpy<2 (pymarlzooplus's own pin); setuptools<81 (sacred imports pkg_resources); lbforaging
2.0 and rware 2.0 (the versions this package wraps); pymarlzooplus itself with --no-deps, because its
requirements name pettingzoo[all]==1.24.3, torchvision, transformers, albumentations, autorom,
wandb, pygame and ipython, which only its other envs and algorithms import, and a plain install of
them pulls a CUDA torch build of several GB. What its QMIX, VDN, IQL, IPPO and MAPPO need on `gymma`
is the short list in `PACKAGES` (seaborn: its env registry imports MPE scenarios that import it).

Only LBF (and RWARE) tasks can run there: its `gymma` accepts lbforaging, rware and mpe keys only. A
scenario maps to lbforaging's registered id of the same task, with `sight` passed to gym.make.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
PACKAGES = ["torch==2.13.0", "numpy<2", "setuptools<81", "sacred", "rich", "opencv-python-headless", "scikit-learn",
            "tensorboard-logger", "pyyaml", "gymnasium", "lbforaging>=2.0,<2.1", "rware>=2.0,<2.1", "pandas", "tqdm",
            "scipy", "seaborn", "matplotlib"]
REFERENCE = "pymarlzooplus==1.1.0"
DEFAULT_VENV = Path.home() / ".cache" / "smaclite-dsr" / "reference-venv"


def venv_dir() -> Path:
    return Path(os.environ.get("SMACLITE_REFERENCE_VENV", DEFAULT_VENV)).expanduser()


def reference_python() -> Path | None:
    """The reference venv's python, or None when the venv has not been made."""
    python = venv_dir() / "bin" / "python"
    return python if python.is_file() else None


def require_python() -> Path:
    python = reference_python()
    if python is None:
        raise SystemExit(f"no reference venv at {venv_dir()}: run `python {Path(__file__).name} setup` first")
    return python


def write_params(m: "Mapping", work: Path) -> Path:
    """The reference's config dict for pymarl_side.py's `train`, in `work` (its sacred results go there too)."""
    # env_args inside algo_args: sacred refuses a key on its command line (`with env_args.sight=8`) that
    # gymma.yaml does not have, but takes it as part of the config dict
    params = {"config": m.base, "env-config": "gymma", "algo_args": {**m.algo, "env_args": m.env},
              "results_dir": str(work)}
    path = work / "params.json"
    path.write_text(json.dumps(params, indent=1))
    return path


def setup() -> None:
    venv = venv_dir()
    start = time.time()
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    pip = [str(venv / "bin" / "python"), "-m", "pip", "install", "-q"]
    subprocess.run(pip + PACKAGES, check=True)
    subprocess.run(pip + ["--no-deps", REFERENCE], check=True)
    subprocess.run([str(venv / "bin" / "python"), "-c", "from pymarlzooplus import pymarlzooplus"], check=True)
    print(f"reference venv ready: {venv} ({time.time() - start:.0f} s)")


# ----- the mapping: this package's resolved config -> pymarlzooplus's keys ------------------------
@dataclass
class Mapping:
    base: str
    """pymarlzooplus's algorithm config (config/algs/<base>.yaml) the overrides apply to."""
    algo: dict[str, Any] = field(default_factory=dict)
    env: dict[str, Any] = field(default_factory=dict)
    matched: list[tuple[str, str, Any]] = field(default_factory=list)
    """(our key, reference key, value)."""
    unmatched: list[tuple[str, Any, str]] = field(default_factory=list)
    """(our key, value, why it has no counterpart)."""

    def same(self, ours: str, value: Any, theirs: str | None = None) -> None:
        theirs = theirs or ours
        self.algo[theirs] = value
        self.matched.append((ours, theirs, value))


Q_SAME = ("hidden_dim", "obs_agent_id", "obs_last_action", "lr", "gamma", "batch_size", "buffer_size", "grad_norm_clip",
          "double_q", "standardise_rewards", "epsilon_start", "epsilon_finish", "epsilon_anneal_time",
          "evaluation_epsilon", "mixing_embed_dim", "hypernet_layers", "hypernet_embed")
PPO_SAME = ("critic_type", "hidden_dim", "obs_agent_id", "obs_last_action", "lr", "gamma", "batch_size", "buffer_size",
            "grad_norm_clip", "q_nstep", "epochs", "eps_clip", "entropy_coef", "target_update_interval_or_tau",
            "standardise_rewards", "test_greedy")


def lbf_key(scenario) -> str:
    """lbforaging's registered id of the same task (its sight is passed to gym.make separately)."""
    w, h = scenario.field_size
    if w != h:
        raise ValueError(f"{scenario.name}: lbforaging registers square fields only, this one is {w}x{h}")
    coop = "-coop" if scenario.force_coop else ""
    pen = "-pen" if scenario.penalty else ""
    return f"lbforaging:Foraging-{w}x{h}-{scenario.players}p-{scenario.max_num_food}f{coop}{pen}-v3"


def map_learner(learner: str, algo) -> Mapping:
    """A learner's hyperparameters (its config dataclass) -> the reference's algorithm config."""
    if learner == "q_learning":
        base = {"qmix": "qmix", "vdn": "vdn", None: "iql"}.get(algo.mixer)
        if base is None:
            raise ValueError(f"mixer {algo.mixer!r} has no pymarlzooplus q_learner counterpart")
        m = Mapping(base)
        m.same("mixer", algo.mixer)
        for key in Q_SAME:
            m.same(key, getattr(algo, key))
        # ours counts episodes, the reference its updates (one per episode once the buffer can be sampled)
        m.same("target_update_interval", algo.target_update_interval, "target_update_interval_or_tau")
        if algo.optimizer == "adam":
            m.matched.append(("optimizer", "(q_learner always uses Adam)", "adam"))
            m.unmatched.append(("optim_alpha, optim_eps", (algo.optim_alpha, algo.optim_eps),
                                "RMSprop's constants, unused with Adam"))
        else:
            raise ValueError(f"optimizer {algo.optimizer!r}: pymarlzooplus's q_learner uses Adam only")
        m.algo.update(action_selector="epsilon_greedy", learner="q_learner", agent_output_type="q",
                      standardise_returns=False)
    elif learner == "ppo":
        m = Mapping({"cv_critic": "mappo", "ac_critic": "ippo"}[algo.critic_type])
        for key in PPO_SAME:
            m.same(key, getattr(algo, key))
        m.algo.update(action_selector="soft_policies", learner="ppo_learner", agent_output_type="pi_logits",
                      mask_before_softmax=True, standardise_returns=False, add_value_last_step=True)
    else:
        raise ValueError(f"learner {learner!r} has no pymarlzooplus counterpart here")
    # EPyMARL's "rnn" agent is our GRU agent with use_rnn, and our MLP agent without
    m.algo.update(agent="rnn", use_rnn=algo.agent == "gru")
    m.matched.append(("agent", "agent, use_rnn", f"rnn, {algo.agent == 'gru'}"))
    m.unmatched.append(("skip_padding", algo.skip_padding,
                        "ours only: the GRU and mixers skip padded steps; the same loss (tests/test_reference.py)"))
    return m


def map_config(cfg) -> Mapping:
    """A resolved TrainConfig -> the reference's config; raises ValueError where a run cannot be mapped."""
    from smaclite_dsr.scenario import load_scenario

    m = map_learner(cfg.learner, cfg.algo)
    m.same("t_max", cfg.t_max)
    m.same("test_interval", cfg.test_interval)
    m.same("test_episodes", cfg.test_episodes, "test_nepisode")
    for theirs in ("log_interval", "runner_log_interval", "learner_log_interval"):
        m.same("log_interval", cfg.log_interval, theirs)
    m.same("parallel_envs", cfg.parallel_envs, "batch_size_run")
    m.same("runner", cfg.runner, "runner")
    m.same("seed", cfg.seed, "seed")
    m.same("device", cfg.device.startswith("cuda"), "use_cuda")
    m.algo.update(save_model=False, use_tensorboard=False)
    if not cfg.timeout_as_terminal:
        m.unmatched.append(("timeout_as_terminal", False, "the reference's gymma reports no truncation: a "
                            "timeout is always a terminal there (set timeout_as_terminal=true to match)"))
    else:
        m.matched.append(("timeout_as_terminal", "(gymma: a timeout is a terminal)", True))
    for key, why in (("torch_threads", "the reference sets one torch thread"),
                     ("test_parallel_envs", "the reference plays test episodes one at a time"),
                     ("save_interval", "the reference saves no models here"), ("keep_checkpoints", ""),
                     ("save_buffer", ""), ("overlap_collection", "ours only")):
        m.unmatched.append((key, getattr(cfg, key), why or "ours only (checkpoints)"))

    scenario = load_scenario(cfg.scenario)
    if scenario.kind != "lbf":
        raise ValueError(f"{cfg.scenario} is a {scenario.kind} scenario: pymarlzooplus's gymma runs lbforaging, rware "
                         "and mpe keys only; the reference runs LBF tasks here")
    if cfg.sight.mode != "fixed" or len(cfg.sight.ranges) != 1:
        raise ValueError("the reference has no sight controller: run it at one fixed range")
    env_args = dict(cfg.env_args)
    avail = env_args.pop("avail_actions", scenario.avail_actions)
    if avail != "all":
        raise ValueError("the reference's gymma reports every action available on LBF: run ours with "
                         "env_args.avail_actions=all to compare")
    m.matched.append(("env_args.avail_actions", "(gymma: every action available)", "all"))
    limit = int(env_args.pop("episode_limit", scenario.episode_limit))
    if env_args:
        raise ValueError(f"env_args {sorted(env_args)} have no reference counterpart")
    d = int(cfg.sight.ranges[0])
    m.env = {"key": lbf_key(scenario), "time_limit": limit, "seed": cfg.seed, "sight": d}
    m.matched += [("scenario", "env_args.key", m.env["key"]), ("episode_limit", "env_args.time_limit", limit),
                  ("sight", "env_args.sight", d), ("seed", "env_args.seed", cfg.seed)]
    for key in ("min_player_level", "max_player_level", "min_food_level", "max_food_level"):
        m.matched.append((f"scenario.{key}", "(lbforaging's registered id)", getattr(scenario, key)))
    return m


def print_mapping(m: Mapping) -> None:
    print(f"reference config: pymarlzooplus config/algs/{m.base}.yaml with gymma")
    print("matched (ours -> reference = value):")
    for ours, theirs, value in m.matched:
        print(f"  {ours:28s} -> {theirs} = {value!r}")
    print("not matched (ours = value: why):")
    for ours, value, why in m.unmatched:
        print(f"  {ours:28s} = {value!r}: {why}")


# ----- a reference run, and its record in this package's form -------------------------------------
def record_from_sacred(info_path: Path, run_dir: Path, cfg, mapping: Mapping) -> None:
    """metrics.jsonl (one line per test point: test/return_mean, test/return_std, test/ep_length_mean,
    train/return_mean from the latest log) and config.yaml from sacred's info.json; done.json once
    sacred's run.json beside it says COMPLETED (EPyMARL's last test comes at most one test interval
    before t_max, not at it, so the last test point does not say whether the run ended)."""
    import yaml

    def plain(v):  # sacred writes numpy scalars as {"py/object": "numpy.float64", "value": ...}
        return v["value"] if isinstance(v, dict) and "value" in v else v

    info = {k: [plain(v) for v in vs] for k, vs in json.loads(info_path.read_text()).items()}
    steps = info.get("test_return_mean_T", [])
    train_t, train_r = info.get("return_mean_T", []), info.get("return_mean", [])
    lines = []
    for i, t in enumerate(steps):
        line = {"step": int(t)}
        for ours, theirs in (("test/return_mean", "test_return_mean"), ("test/return_std", "test_return_std"),
                             ("test/ep_length_mean", "test_ep_length_mean")):
            if i < len(info.get(theirs, [])):
                line[ours] = float(info[theirs][i])
        earlier = [r for tt, r in zip(train_t, train_r) if tt <= t]
        if earlier:
            line["train/return_mean"] = float(earlier[-1])
        lines.append(line)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "metrics.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    config = {"implementation": REFERENCE, "scenario": cfg.scenario, "trainer": cfg.trainer, "seed": cfg.seed,
              "t_max": cfg.t_max, "sight": {"mode": "fixed", "ranges": [float(r) for r in cfg.sight.ranges]},
              "reference_config": mapping.base, "algo_args": mapping.algo, "env_args": mapping.env}
    (run_dir / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    status = info_path.with_name("run.json")
    completed = status.is_file() and json.loads(status.read_text()).get("status") == "COMPLETED"
    if lines and (completed or lines[-1]["step"] >= cfg.t_max):
        (run_dir / "done.json").write_text(json.dumps({"t_max": cfg.t_max, "result": lines[-1]}, indent=1))


def run_dir_of(cfg, out: Path) -> Path:
    """Beside the sweep's <scenario>/<trainer>+sight=<d>/seed<k>, as one more method of the report."""
    d = int(cfg.sight.ranges[0])
    return out / Path(cfg.scenario).stem / f"pymarlzooplus-{cfg.trainer}+sight={d}" / f"seed{cfg.seed}"


def newest_info(run_dir: Path) -> Path:
    infos = sorted((run_dir / "reference").glob("results/sacred/*/*/*/info.json"), key=lambda p: p.stat().st_mtime)
    if not infos:
        raise SystemExit(f"no sacred info.json under {run_dir / 'reference'} (see stdout.log there)")
    return infos[-1]


def record(cfg, m: Mapping, run_dir: Path) -> None:
    """The record of a reference run in progress or stopped (sacred writes info.json as it goes): its
    test points so far, without done.json until sacred says the run completed."""
    record_from_sacred(newest_info(run_dir), run_dir, cfg, m)
    print(f"record written: {run_dir}")


def run(cfg, m: Mapping, out: Path) -> Path:
    python = require_python()
    print_mapping(m)
    run_dir = run_dir_of(cfg, out)
    work = run_dir / "reference"
    work.mkdir(parents=True, exist_ok=True)
    params = write_params(m, work)
    start = time.time()
    with open(work / "stdout.log", "w") as log:
        subprocess.run([str(python), str(HERE / "pymarl_side.py"), "train", str(params)],
                       stdout=log, stderr=subprocess.STDOUT, check=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
    record_from_sacred(newest_info(run_dir), run_dir, cfg, m)
    seconds = time.time() - start
    (run_dir / "timing.json").write_text(json.dumps({"seconds": seconds, "steps_per_s": cfg.t_max / seconds}))
    print(f"reference run done in {seconds:.0f} s ({cfg.t_max / seconds:.0f} env steps/s): {run_dir}")
    return run_dir


def bench(cfg, steps: int, out: Path) -> None:
    """Env steps per second of this package's run and the reference's on the same config for `steps`
    steps (updates and test points included), started together and each pinned to its own core, so
    that both see the same machine."""
    python = require_python()
    import dataclasses
    import shutil

    cfg = dataclasses.replace(cfg, t_max=steps)
    m = map_config(cfg)
    out = out / f"bench-{time.strftime('%Y%m%d-%H%M%S')}"
    work = out / "reference"
    work.mkdir(parents=True)
    params = write_params(m, work)
    sets = [f"{k}={v}" for k, v in (("test_interval", cfg.test_interval), ("test_episodes", cfg.test_episodes),
                                     ("timeout_as_terminal", str(cfg.timeout_as_terminal).lower()))]
    sets += [f"env_args.{k}={v}" for k, v in cfg.env_args.items()]
    ours = [shutil.which("smaclite-train") or "smaclite-train", cfg.scenario, cfg.trainer, "--seed", str(cfg.seed),
            "--t-max", str(steps), "--sight", f"{cfg.sight.ranges[0]:g}", "--out", str(out / "ours"), "--no-progress"]
    for item in sets:
        ours += ["--set", item]
    theirs = [str(python), str(HERE / "pymarl_side.py"), "train", str(params)]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    cores = sorted(os.sched_getaffinity(0))
    pin = (lambda c, cmd: ["taskset", "-c", str(c), *cmd]) if shutil.which("taskset") and len(cores) >= 2 else \
        (lambda c, cmd: cmd)
    start = time.time()
    procs = {}
    for name, cmd, core in (("ours", ours, cores[0]), ("reference", theirs, cores[-1])):
        log = open(out / f"{name}.log", "w")
        proc = subprocess.Popen(pin(core, cmd), stdout=log, stderr=subprocess.STDOUT, env=env)
        procs[name] = (proc, log, time.time())
    seconds: dict[str, float] = {}
    while len(seconds) < len(procs):  # each one's own end, whichever finishes first
        for name, (proc, log, t0) in procs.items():
            if name not in seconds and proc.poll() is not None:
                if proc.returncode != 0:
                    raise SystemExit(f"{name} failed: see {out / (name + '.log')}")
                seconds[name] = time.time() - t0
                log.close()
        time.sleep(0.05)
    print(f"{cfg.scenario} {cfg.trainer}, {steps:,} env steps each, started together, one core each "
          f"({'pinned' if len(cores) >= 2 else 'not pinned'}); wall {time.time() - start:.0f} s")
    for name, t in seconds.items():
        print(f"  {name:10s} {t:7.1f} s  {steps / t:7.1f} env steps/s")
    print(f"  ours / reference: {seconds['reference'] / seconds['ours']:.2f}x")


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("setup", help="make the reference venv")
    for name in ("keys", "run", "record", "bench"):
        q = sub.add_parser(name)
        q.add_argument("scenario")
        q.add_argument("trainer")
        q.add_argument("--seed", type=int, default=0)
        q.add_argument("--t-max", type=int, default=None)
        q.add_argument("--sight", type=float, default=None, help="the fixed sight range d (default: the scenario's)")
        q.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
        q.add_argument("--out", type=Path, default=Path("runs"))
        if name == "bench":
            q.add_argument("--steps", type=int, default=20000, help="env steps of each run")
        if name == "record":
            q.add_argument("--run-dir", type=Path, default=None, help="the run's folder (default: as `run` names it)")
    args = p.parse_args(argv)
    if args.command == "setup":
        return setup()
    from smaclite_dsr.train.config import parse_set, resolve_config

    flags = {"seed": args.seed, **({"t_max": args.t_max} if args.t_max else {}),
             **({"sight.mode": "fixed", "sight.ranges": [args.sight]} if args.sight is not None else {})}
    try:  # a run the reference cannot make is refused in one line, before anything starts
        cfg = resolve_config(args.scenario, args.trainer, parse_set(args.set), flags=flags)
        if not cfg.sight.ranges:
            from smaclite_dsr.train.loop import resolve_sight
            cfg = resolve_sight(cfg)
        m = map_config(cfg)
    except ValueError as exc:  # ConfigError among them
        sys.exit(f"reference.py {args.command}: {exc}")
    if args.command == "keys":
        print_mapping(m)
    elif args.command == "bench":
        bench(cfg, args.steps, args.out.expanduser())  # maps its own shortened config
    elif args.command == "record":
        record(cfg, m, (args.run_dir or run_dir_of(cfg, args.out)).expanduser())
    else:
        run(cfg, m, args.out.expanduser())


if __name__ == "__main__":
    main()
