"""How fast `smaclite-train` answers what needs no training: help, a mistake in a command line, a listing.

    python benchmarks/bench_cli.py [--repeats 5]

Each command runs as a fresh process (`python -m smaclite_dsr.cli ...`, as the console script does), one at
a time on one core; the figure is the median wall time over `--repeats`. Beside it, the ratio to
`python -c "import torch"` on the same host, so hosts of different speeds compare: a command below 1.0
answered without loading torch. The commands run in turn within each repeat, so a slow spell of a shared
host hits all of them.
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BAD_EXPERIMENT = Path(tempfile.gettempdir()) / "bench_cli_bad_experiment.yaml"
"""An experiment file with a misspelt modifier, written at the start (what `sweep` is to refuse)."""

COMMANDS = {
    "python -c pass": ["-c", "pass"],
    "python -c 'import torch'": ["-c", "import torch"],
    "smaclite-train -h": ["-m", "smaclite_dsr.cli", "-h"],
    "unknown scenario": ["-m", "smaclite_dsr.cli", "nowhere", "qmix"],
    "unknown --set key": ["-m", "smaclite_dsr.cli", "3m", "qmix", "--set", "lrr=1"],
    "bad --set value": ["-m", "smaclite_dsr.cli", "3m", "qmix", "--set", "lr=-1"],
    "bad --dsr": ["-m", "smaclite_dsr.cli", "3m", "qmix", "--dsr", "2,x"],
    "scenarios": ["-m", "smaclite_dsr.cli", "scenarios"],
    "3m qmix -h (settings)": ["-m", "smaclite_dsr.cli", "3m", "qmix", "-h"],
    "report -h": ["-m", "smaclite_dsr.cli", "report", "-h"],
    "sweep -h": ["-m", "smaclite_dsr.cli", "sweep", "-h"],
    "compare -h": ["-m", "smaclite_dsr.cli", "compare", "-h"],
    "eval -h": ["-m", "smaclite_dsr.cli", "eval", "-h"],
    "sweep: bad experiment file": ["-m", "smaclite_dsr.cli", "sweep", str(BAD_EXPERIMENT)],
    "--resume with a changed flag": ["-m", "smaclite_dsr.cli", "--resume", "runs/none/seed0", "--seed", "1"],
    # issue 53's classes, one example each: refused before torch, numba or an env loads
    "eval --episodes 10^100": ["-m", "smaclite_dsr.cli", "eval", "runs/none/seed0", "--episodes", "1" + "0" * 100],
    "eval: not a run folder": ["-m", "smaclite_dsr.cli", "eval", "runs/none/seed0"],
    "replay --fps 0": ["-m", "smaclite_dsr.cli", "replay", "3m", "--fps", "0"],
    "replay --sight nan": ["-m", "smaclite_dsr.cli", "replay", "3m", "--sight", "nan"],
    "sweep --scale inf": ["-m", "smaclite_dsr.cli", "sweep", "experiments/cpu-dilemma.yaml", "--scale", "inf"],
    "sweep --only ''": ["-m", "smaclite_dsr.cli", "sweep", "experiments/cpu-dilemma.yaml", "--only", ""],
    "sweep --set t_max=-1": ["-m", "smaclite_dsr.cli", "sweep", "experiments/cpu-dilemma.yaml", "--set", "t_max=-1"],
    "compare qmix,qmix": ["-m", "smaclite_dsr.cli", "compare", "3m", "--methods", "qmix,qmix", "--t-max", "10"],
    "compare qmix+cama": ["-m", "smaclite_dsr.cli", "compare", "3m", "--methods", "qmix+cama", "--t-max", "10"],
    "demo --seeds 10^9": ["-m", "smaclite_dsr.cli", "demo", "--seeds", "1000000000"],
    "--out under /proc": ["-m", "smaclite_dsr.cli", "3m", "qmix", "--out", "/proc/x"],
    "--out ''": ["-m", "smaclite_dsr.cli", "3m", "qmix", "--out", ""],
    "report --out under a file": ["-m", "smaclite_dsr.cli", "report", "docs/results/smac-sight/runs", "--out",
                                  f"{BAD_EXPERIMENT}/x"],
    "report --metric bogus/x": ["-m", "smaclite_dsr.cli", "report", "docs/results/smac-sight/runs", "--metric",
                                "bogus/x"],
    "scenario ../scenarios/3m": ["-m", "smaclite_dsr.cli", "../scenarios/3m", "qmix"],
}
"""Run from the checkout's root (the experiment file and the study records are its own)."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    BAD_EXPERIMENT.write_text("groups: [{scenarios: [3m], trainers: [qmix], variants: [sight=9+dsx]}]\n")
    times: dict[str, list[float]] = {name: [] for name in COMMANDS}
    for _ in range(args.repeats):
        for name, argv in COMMANDS.items():
            t0 = time.perf_counter()
            subprocess.run([sys.executable, *argv], capture_output=True, check=False)
            times[name].append(time.perf_counter() - t0)
    torch_s = statistics.median(times["python -c 'import torch'"])
    print(f"{'command':<30} {'median s':>9} {'/ import torch':>15}   (one process at a time, 1 core, "
          f"{args.repeats} repeats)")
    for name, values in times.items():
        median = statistics.median(values)
        print(f"{name:<30} {median:>9.2f} {median / torch_s:>15.2f}")


if __name__ == "__main__":
    main()
