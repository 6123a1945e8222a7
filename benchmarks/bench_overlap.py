"""Does collection overlap with the update if it runs in a second thread? The upper bound for a
one-update-lag loop built on threads, measured before building one.

    python benchmarks/bench_overlap.py                                   # MAPPO on LBF and 8m_vs_9m, QMIX on 8m_vs_9m
    python benchmarks/bench_overlap.py --case qmix:lbf-10x10-4p-2f-coop

For each trainer and scenario it trains briefly (so the buffer holds real episodes), then times, on a
copy of the learner so the acting network is never written while it acts: collecting one round (the
parallel runner's 10 episodes in lock-step, or the episode runner's next finished episode), one
update, and the two started together, the update in a `threading.Thread`. Overlapped as well as two
cores allow, the last would be the larger of the first two; under Python's global lock it is about
their sum. One torch thread each. The loop's `overlap_collection` therefore plays the rounds in a
second process (`python benchmarks/bench_ppo.py --set overlap_collection=true` measures it). Not a
test: numbers depend on the machine and its load.
"""
from __future__ import annotations

import argparse
import copy
import dataclasses
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from smaclite_dsr.train.config import parse_set, resolve_config  # noqa: E402
from smaclite_dsr.train.loop import Run, resolve_sight  # noqa: E402

CASES = ["mappo:lbf-10x10-4p-2f-coop", "mappo:8m_vs_9m", "qmix:8m_vs_9m"]


def measure(trainer: str, scenario: str, repeats: int) -> dict[str, float]:
    overrides = parse_set(["test_interval=1000000000", "log_interval=1000000000", "save_interval=1000000000",
                           "test_episodes=1", "test_parallel_envs=1", "save_buffer=false"])
    cfg = resolve_sight(resolve_config(scenario, trainer, overrides, {"torch_threads": 1}))
    with tempfile.TemporaryDirectory() as tmp:
        run = Run(dataclasses.replace(cfg, t_max=3000), Path(tmp) / "run", tensorboard=False)
        run.train(progress=False)
        batch = run.buffer.sample(cfg.algo.batch_size, np.random.default_rng(0))
        learner = copy.deepcopy(run.learner)

        def collect() -> None:
            if cfg.runner == "parallel":
                run.start_round()
                recording = np.ones(run.n_envs, dtype=bool)
                while recording.any():
                    recording[run.step(recording)] = False
            else:
                while not run.step().size:
                    pass
                run.choose_sight(np.arange(run.n_envs))

        def both() -> None:
            worker = threading.Thread(target=learner.train, args=(batch, 0))
            worker.start()
            collect()
            worker.join()

        def timed(fn) -> float:
            t0 = time.perf_counter()
            fn()
            return time.perf_counter() - t0

        collect(), learner.train(batch, 0)  # warm-up
        times: dict[str, list[float]] = {"collect": [], "update": [], "together": []}
        for _ in range(repeats):
            times["collect"].append(timed(collect))
            times["update"].append(timed(lambda: learner.train(batch, 0)))
            times["together"].append(timed(both))
        run.close()
    return {k: 1000 * float(np.median(v)) for k, v in times.items()}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--case", action="append", metavar="TRAINER:SCENARIO", help=f"default: {' '.join(CASES)}")
    p.add_argument("--repeats", type=int, default=6, help="timed repeats (medians are printed)")
    args = p.parse_args()
    torch.set_num_threads(1)
    print("collection and update, one after the other and in two threads (medians, ms; torch threads 1 of 2 cores)")
    for case in args.case or CASES:
        trainer, _, scenario = case.partition(":")
        r = measure(trainer, scenario, args.repeats)
        serial, ideal = r["collect"] + r["update"], max(r["collect"], r["update"])
        print(f"  {trainer:<6} {scenario:<24} collect {r['collect']:6.0f}  update {r['update']:6.0f}  "
              f"one after the other {serial:6.0f}  in two threads {r['together']:6.0f}  "
              f"(fully overlapped: {ideal:.0f}, {serial / ideal:.2f}x)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
