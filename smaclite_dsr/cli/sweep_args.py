"""Run an experiment file: expand its grid (scenarios x trainers x variants x seeds), print it, run it.

  smaclite-train sweep experiments/paper-table1.yaml --out runs/paper-table1
  smaclite-train sweep experiments/paper-table1.yaml --only 'lbf-*' --only 8m_vs_9m --seeds 3 --scale 0.01
  smaclite-train sweep experiments/paper-ablation.yaml --list
  smaclite-train sweep experiments/paper-algorithms.yaml --backend ray --address auto --out /shared/runs

Every run has an index (its place in the grid) and a name, <scenario>/<method>/seed<k>, which is also
its folder under OUT. The same command resumes a sweep: a finished run is skipped, a killed one
continues from its last checkpoint, a failed one is reported with its error and the others go on
(the exit status is 1 when any failed). With --results DIR (a folder of compact records, e.g. a
study's docs/results/<study>/runs/), a run whose record is in DIR counts as finished, and each run's
record is copied there as it ends: a sweep stopped on one machine continues on another from the
records alone (`smaclite-train report DIR` reads them). --order seed runs seed 0 of every cell first.
--only takes indices ('0-9,12'), a group's name, globs on the name
('8m_vs_9m/*', '*+dsr/*', '*/seed0') or a plain substring ('lbf-10x10-4p-2f-coop/'); it is repeatable.
--scale multiplies each budget and the settings counted in env steps or episodes (test and log
intervals, epsilon_anneal_time, the SW-UCB window), so a shortened sweep keeps the shape of the full
one; settings given with --set are taken as they are. Test points keep their number, so on a short
sweep --set test_episodes=20 keeps testing cheap. Backends: a local process pool (default) or Ray
(the `ray` extra: `pip install -e ".[ray]"` from a checkout; one training run per Ray task, every
node writing to OUT, which must be a folder they share). At the end the report is written (`smaclite-train report OUT`).
"""
# (The docstring above is the command's `-h`.) The arguments live apart from the run (`cli.sweep`), which
# loads torch and the simulators, so `-h` and a mistyped option are answered in a fraction of a second.
from __future__ import annotations

import argparse

from smaclite_dsr.cli.values import integer, number, output_folder
from smaclite_dsr.experiments import sweep
from smaclite_dsr.experiments.experiment_file import MAX_RUNS, check_seed_count, load_experiment
from smaclite_dsr.experiments.resources import RETRIES, RunResources
from smaclite_dsr.train.config import MAX_T_MAX, parse_set
from smaclite_dsr.validate import ConfigError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="experiment file (YAML), e.g. experiments/paper-table1.yaml")
    parser.add_argument("--out", type=output_folder, metavar="DIR",
                        help="folder of runs (default: runs/<experiment name>)")
    parser.add_argument("--only", action="append", default=[], metavar="PATTERN",
                        help="run only the matching part of the grid: indices (0-9,12), a group's name, a glob on "
                             "<scenario>/<method>/seed<k>, or a substring; repeatable (union)")
    parser.add_argument("--seeds", type=integer(1, MAX_RUNS, "a number of seeds"), metavar="N",
                        help="seeds 0..N-1 instead of the file's")
    parser.add_argument("--scale", type=number(0.0, 1e6, low_open=True, what="a scale"), default=1.0, metavar="F",
                        help="multiply budgets (and step-counted settings) by F, e.g. 0.01 (default 1)")
    parser.add_argument("--set", action="extend", nargs="+", default=[], metavar="KEY=VALUE",
                        help="override settings of every run, unscaled (as smaclite-train --set)")
    parser.add_argument("--workers", type=WORKERS, metavar="N",
                        help="local runs at a time (default: the CPU count; with Ray, the cluster's CPUs decide)")
    parser.add_argument("--backend", choices=["local", "ray"], default="local",
                        help="local process pool (default) or a Ray cluster")
    parser.add_argument("--address", metavar="ADDR",
                        help="Ray cluster address (HEAD:6379, auto, ray://HEAD:10001); default: a local Ray instance")
    parser.add_argument("--cpus-per-run", type=integer(1, 4096, "a number of CPUs"), default=1, metavar="N",
                        help="CPUs each run is given: a Ray task's request, and the run's torch threads (default 1)")
    parser.add_argument("--gpus-per-run", type=number(0.0, 1024.0, what="a number of GPUs"), default=0.0, metavar="G",
                        help="GPUs each Ray task asks for (a fraction shares a GPU); above 0 the run trains on "
                             "cuda (default 0)")
    parser.add_argument("--retries", type=integer(0, 1000, "a number of retries"), default=RETRIES, metavar="N",
                        help=f"Ray: times a run whose node or worker is lost is retried, each retry continuing "
                             f"from its last checkpoint (default {RETRIES})")
    parser.add_argument("--results", type=output_folder, metavar="DIR",
                        help="a folder of runs' compact records (config, metrics, sight choices): a run whose record "
                             "is there counts as finished, and each run's record is copied there as it ends")
    parser.add_argument("--order", choices=["grid", "seed"], default="grid",
                        help="run order: the grid's (default), or seed by seed (seed 0 of every cell first), so a "
                             "sweep stopped part-way leaves its cells with equal seed counts")
    parser.add_argument("--status-every", type=number(0.0, 86400.0, low_open=True, what="seconds"), default=20.0,
                        metavar="S",
                        help="seconds between the lines that show each running run (per node on Ray; default 20)")
    parser.add_argument("--list", action="store_true", help="print the grid (index, state, name, t_max) and stop")
    parser.add_argument("--no-report", action="store_true", help="do not write the report at the end")


MAX_WORKERS = 1024
"""The most local worker processes (each a training run): beyond the cores, they only compete."""
WORKERS = integer(1, MAX_WORKERS, "a number of processes")


def check_workers(workers: int | None) -> None:
    if workers is not None and not 1 <= workers <= MAX_WORKERS:
        raise ConfigError(f"--workers: expected a number of processes in 1..{MAX_WORKERS:,}, got {workers}")


def check(args: argparse.Namespace) -> None:
    """The experiment file (`args.experiment`, with --seeds applied) and the --set items (`args.sets`),
    read and checked before the sweep loads torch: a mistake names the file and the field at once."""
    if args.seeds is not None and args.seeds < 1:
        raise ConfigError("--seeds must be positive")
    if args.seeds is not None:
        check_seed_count(args.seeds, "--seeds")
    check_workers(args.workers)
    args.resources = RunResources(args.cpus_per_run, args.gpus_per_run)
    if args.backend == "local" and args.gpus_per_run:
        raise ConfigError(f"--gpus-per-run {args.gpus_per_run:g}: GPUs are a Ray resource (--backend ray); on the "
                          "local pool, --set device=cuda trains every run on this machine's GPU")
    if not args.status_every > 0:
        raise ConfigError(f"--status-every: expected a positive number of seconds, got {args.status_every:g}")
    if args.retries < 0:
        raise ConfigError(f"--retries: expected a whole number >= 0, got {args.retries}")
    exp = load_experiment(args.file)
    args.experiment = exp if args.seeds is None else exp.with_seeds(args.seeds)
    args.sets = parse_set(args.set)
    threads = ["--set torch_threads"] if "torch_threads" in args.sets else []
    threads += [f"{g.where}.overrides.torch_threads" for g in exp.groups if "torch_threads" in dict(g.overrides)]
    if threads:
        raise ConfigError(f"{threads[0]}: a sweep gives each run --cpus-per-run CPUs and as many torch threads")
    t_max = args.sets.get("t_max")
    if "t_max" in args.sets and (isinstance(t_max, bool) or not isinstance(t_max, int) or not 1 <= t_max <= MAX_T_MAX):
        raise ConfigError(f"--set t_max={t_max!r}: expected a budget in 1..{MAX_T_MAX:,} env steps")
    args.grid = sweep.expand(args.experiment, scale=args.scale, sets=args.sets)  # every run's config, checked
    args.chosen = sweep.select(args.grid, args.only)
