"""Fuzz benchmark (not a test): thousands of hostile scenario files, each mutated from a shipped one, and
for each either a clear error or an accepted env that plays, all within 2 seconds.

Mutation classes (each case applies one or two, drawn from a seeded generator; counts three times as
often as the others, as they are what reaches the envs):
  deep       a value replaced by sequences or mappings nested 8 to 10,000 deep
  bomb       "billion laughs": anchors &l0..&lN, each a list of aliases of the one before, under an
             unused key or referenced from a field; a recursive alias; merge keys (<<) of a bomb
  string     a string (or a key) of 100 to 5,000,000 characters
  number     integers of 10 to 5,000 digits, 2**63, floats beyond float64, inf, nan, hex, -0.0
  type       a value of another type: null, bool, string, list, mapping, date, binary, set, a Python tag
  count      a count or size scaled by 0.5 to 1,000,000 or set near a bound (63, 64, 65, 1024, 2**63),
             sometimes with a second number scaled too, or a list repeated up to 1,000 times
  structure  a key deleted, duplicated or unknown; the text cut short, tabs, bytes that are not UTF-8,
             several documents, an empty file, a top-level list

Each case is written to a file and run by a worker process: `make_vec_env(file, 2, seed=0)`, reset, then
up to 20 steps of random available actions (or the end of the episode), checking that observations,
states and rewards are finite. Outcomes:
  clear error         a ConfigError whose message starts with the file's path
  accepted, finite    the env played with finite values
  unclear error       any other exception (type and message printed), or a non-finite value
  crashed / hung      the worker died, or did not answer within --timeout (it is then replaced)
and separately the cases that took over 2 s (wall time of the case in the worker, imports and JIT
warm-up excluded) and the largest growth of resident memory during a case (the peak VmHWM, reset
before each case, less the resident size before it).

Then the command lines (CLI_CASES): counts that crashed or hung `smaclite-train` (--threads 100000, --dsr
1:100000000, a sweep of 10^9 seeds), names over the OS's limits or leaving --out, a buffer larger than
memory, paths through a file, a FIFO, a folder or /dev/zero as a YAML file. Each runs as its own process
(`python -m smaclite_dsr.cli ...`) under --cli-timeout, and must be refused with one error line, exit
status 2, nothing written under its OUT; outcomes: clear error, accepted (it ran: a failure here), unclear
(a traceback or several lines), crashed (killed by a signal), hung (no answer in time), and separately
those over 2 s of wall time (a fresh process: Python's start and the package's imports included).

Usage: nice -n 5 python benchmarks/fuzz_scenarios.py [--cases 4000] [--seed 0] [--workers 1]
       [--timeout 20] [--keep DIR] [--cli-timeout 60] [--no-cli | --cli-only]
       (--keep writes the files of the cases that were not clear or fast)
"""
from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import queue
import random
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
BASES = sorted(p for p in (ROOT / "scenarios").glob("*.yaml") if p.stem != "units")
SLOT = "__SLOT__"
LIMIT_S = 2.0
STEPS = 20
BOUNDS = [0, 1, 2, 3, 7, 8, 9, 10, 31, 32, 33, 63, 64, 65, 127, 128, 129, 1023, 1024, 1025, 100_000, 100_001,
          2 ** 31, 2 ** 63, -1, -(2 ** 63)]


# ----- mutations: each returns YAML text --------------------------------------------------------------
def _paths(node, prefix=()):
    """Every place in a YAML tree: (path, value), containers included."""
    yield prefix, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _put(tree, path, value):
    node = tree
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def _slot(rng: random.Random, tree: dict, snippet: str, strings: bool = False) -> str:
    """The tree as YAML with `snippet` (raw YAML text, one line) at a random place (with `strings`, a
    string's), or under a new key."""
    places = [p for p, v in _paths(tree) if p and (not strings or isinstance(v, str))]
    tree = _copy(tree)
    if places and rng.random() < 0.85:
        _put(tree, rng.choice(places), SLOT)
    else:
        tree[rng.choice(["extra", "name", "units", "notes"])] = SLOT
    return yaml.safe_dump(tree, sort_keys=False, width=10 ** 9).replace(SLOT, snippet, 1)


def _copy(value):
    if isinstance(value, dict):
        return {k: _copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_copy(v) for v in value]
    return value


def deep(rng, tree, text):
    k = rng.choice([8, 32, 63, 64, 65, 100, 500, 2000, 10_000])
    if rng.random() < 0.5:
        snippet = "[" * k + "1" + "]" * k
    else:
        snippet = "{a: " * k + "1" + "}" * k
    if rng.random() < 0.2:  # block style: indentation, not brackets
        body = "".join("  " * i + f"k{i}:\n" for i in range(min(k, 3000))) + "  " * min(k, 3000) + "x: 1\n"
        return text + "nested:\n" + "".join("  " + line + "\n" for line in body.splitlines())
    return _slot(rng, tree, snippet)


def bomb(rng, tree, text):
    levels, fan = rng.randint(2, 15), rng.randint(2, 10)
    lines = ["lol0: &l0 [" + ", ".join(["lol"] * fan) + "]"]
    lines += [f"lol{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * fan) + "]" for i in range(1, levels)]
    kind = rng.random()
    if kind < 0.15:
        return text + "loop: &r [1, *r]\n"
    if kind < 0.3:
        return text + "\n".join(lines) + f"\nmerged:\n  <<: [{', '.join(['*l0'] * fan)}]\n"
    body = text + "\n".join(lines) + "\n"
    if kind < 0.6:  # under unused keys only
        return body
    out = _slot(rng, tree, f"*l{levels - 1}")  # referenced from a field: the anchors must come first
    return "\n".join(lines) + "\n" + out


def string(rng, tree, text):
    n = rng.choice([100, 10_000, 100_000, 1_000_000, 1_048_000, 1_100_000, 5_000_000])
    chars = rng.choice(["x", "é", "a b ", "\\u2603"])
    s = (chars * (n // len(chars) + 1))[:n]
    if rng.random() < 0.2:
        return text + s + ": 1\n"  # a huge key
    quoted = '"' + s + '"' if rng.random() < 0.5 else s
    return _slot(rng, tree, quoted, strings=True)


def number(rng, tree, text):
    digits = rng.choice([10, 19, 20, 100, 308, 309, 4300, 4301, 5000])
    snippet = rng.choice([
        "9" * digits, "-" + "9" * digits, str(2 ** 63), str(-(2 ** 63) - 1), "1e308", "1e309", "-1e309", ".inf",
        "-.inf", ".nan", "-0.0", "0x7fffffffffffffff", "0o777777777777777777777", "1_000_000_000_000",
        "1e-320", "4.9e-324", "12345678901234567890.5", "0b1" + "0" * 80,
    ])
    return _slot(rng, tree, snippet)


def wrong_type(rng, tree, text):
    snippet = rng.choice(["null", "true", "false", "'text'", "[]", "{}", "[1, 2]", "{a: 1}", "2001-12-14",
                          "!!binary aGVsbG8=", "!!set {a, b}", "!!python/object:os.system {}", "~", "''",
                          "[null, null]", "{marine: null}", "!!omap [a: 1]", "2001-13-45", "!!timestamp x"])
    return _slot(rng, tree, snippet)


def count(rng, tree, text):
    tree = _copy(tree)
    ints = [(p, v) for p, v in _paths(tree) if p and isinstance(v, int) and not isinstance(v, bool)]
    lists = [(p, v) for p, v in _paths(tree) if p and isinstance(v, list) and v]
    if lists and rng.random() < 0.2:
        path, value = rng.choice(lists)
        _put(tree, path, value * rng.choice([2, 10, 100, 1000]))
        return yaml.safe_dump(tree, sort_keys=False)
    if not ints:
        return number(rng, tree, text)
    path, value = rng.choice(ints)
    if rng.random() < 0.6:
        new = int(value * rng.choice([0.5, 1.5, 2, 3, 10, 100, 1000, 10 ** 6])) + rng.choice([0, 0, 1, -1])
    else:
        new = rng.choice(BOUNDS)
    _put(tree, path, new)
    if rng.random() < 0.3:  # sizes often move together
        floats = [(p, v) for p, v in _paths(tree) if p and isinstance(v, (int, float)) and not isinstance(v, bool)]
        p2, v2 = rng.choice(floats)
        _put(tree, p2, type(v2)(v2 * rng.choice([2, 10, 100])))
    return yaml.safe_dump(tree, sort_keys=False)


def structure(rng, tree, text):
    tree = _copy(tree)
    kind = rng.randrange(10)
    if kind == 0 and tree:
        del tree[rng.choice(list(tree))]
        return yaml.safe_dump(tree, sort_keys=False)
    if kind == 1:
        line = rng.choice([ln for ln in text.splitlines() if ln and not ln.startswith((" ", "#", "-"))] or ["a: 1"])
        return text + line + "\n"
    if kind == 2:
        return text + rng.choice(["colour: red", "Name: x", "kind2: lbf", "1: 2", "null: 3", "? [a, b]\n: c"]) + "\n"
    if kind == 3:
        return text[:rng.randrange(len(text))]
    if kind == 4:
        return text.replace("  ", "\t", 1)
    if kind == 5:
        return "\udcff\udcfe" + text  # written as bytes that are not UTF-8
    if kind == 6:
        return text + "---\n" + text
    if kind == 7:
        return rng.choice(["", "\n", "# nothing\n", "---\n...\n"])
    if kind == 8:
        return yaml.safe_dump([tree])
    pos = rng.randrange(len(text))
    return text[:pos] + rng.choice(["{", "}", "[", "]", ":", "&", "*", "!", "|", ">", "'", '"', "%"]) + text[pos:]


MUTATIONS = {"deep": deep, "bomb": bomb, "string": string, "number": number, "type": wrong_type, "count": count,
             "structure": structure}
DRAWS = [*sorted(MUTATIONS), "count", "count"]


def make_case(rng: random.Random) -> tuple[str, str, str]:
    """(base name, mutation names, YAML text) of one case."""
    from smaclite_dsr.validate import ConfigError, parse_yaml

    base = rng.choice(BASES)
    text = base.read_text()
    applied = []
    for name in dict.fromkeys(rng.choice(DRAWS) for _ in range(rng.choice([1, 1, 2]))):
        try:  # the package's bounded parser: the mutated text may be a bomb
            tree = parse_yaml(text)
        except (ConfigError, yaml.YAMLError):  # (and a ConfigError for text that is not UTF-8)
            tree = None
        if not isinstance(tree, dict):  # the next mutation starts again from the shipped file
            tree, text, applied = parse_yaml(base.read_text()), base.read_text(), []
        text = MUTATIONS[name](rng, tree, text)
        applied.append(name)
    return base.stem, "+".join(applied), text


# ----- running a case ---------------------------------------------------------------------------------
def _peak_reset() -> bool:
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")  # resets VmHWM, the peak resident size
        return True
    except OSError:
        return False


def _status_mb(field: str) -> float:
    with open("/proc/self/status") as fh:
        return next(int(ln.split()[1]) for ln in fh if ln.startswith(field)) / 1024


def play(path: str) -> str:
    """Run one case; returns an outcome line, raising nothing."""
    import numpy as np

    import smaclite_dsr
    from smaclite_dsr.validate import ConfigError

    try:
        env = smaclite_dsr.make_vec_env(path, 2, seed=0)
        try:
            obs, state = env.reset()
            rng = np.random.default_rng(0)
            values = [obs, state]
            for _ in range(STEPS):
                avail = env.get_avail_actions()
                if not avail.any(axis=-1).all():
                    return "unclear error|an agent with no available action"
                rewards, terminated, _ = env.step((rng.random(avail.shape) * avail).argmax(-1))
                values += [rewards, env.get_obs(), env.get_state()]
                if terminated.all():
                    break
            if not all(np.isfinite(v).all() for v in values):
                return "unclear error|a non-finite observation, state or reward"
        finally:
            env.close()
        return "accepted, finite|"
    except ConfigError as exc:
        if str(exc).startswith(path):
            return "clear error|"
        return f"unclear error|ConfigError not naming the file: {str(exc)[:200]}"
    except Exception as exc:  # noqa: BLE001 - the point is to see every kind of failure
        return f"unclear error|{type(exc).__name__}: {str(exc)[:200]}"


def worker(jobs, results):
    import numpy as np  # noqa: F401 - imports and JIT caches before the first timed case

    import smaclite_dsr

    for name in ("3m", "dt-sz", "lbf-8x8-2p-2f-coop", "rware-tiny-2ag"):
        env = smaclite_dsr.make_vec_env(name, 2, seed=0)
        env.reset()
        env.step(env.get_avail_actions().argmax(-1))
        env.close()
    results.put(("ready", None, 0.0, 0.0))
    while True:
        job = jobs.get()
        if job is None:
            return
        index, path = job
        before = _status_mb("VmRSS:")
        _peak_reset()
        start = time.perf_counter()
        outcome = play(path)
        results.put((index, outcome, time.perf_counter() - start, _status_mb("VmHWM:") - before))


class Worker:
    def __init__(self, ctx):
        self.jobs, self.results = ctx.Queue(), ctx.Queue()
        self.proc = ctx.Process(target=worker, args=(self.jobs, self.results), daemon=True)
        self.proc.start()
        assert self.results.get(timeout=600)[0] == "ready"

    def run(self, index: int, path: str, timeout: float):
        self.jobs.put((index, path))
        deadline = time.monotonic() + timeout
        while True:
            try:
                return self.results.get(timeout=0.5)
            except queue.Empty:
                if not self.proc.is_alive():
                    return index, f"crashed|exit code {self.proc.exitcode}", timeout, 0.0
                if time.monotonic() > deadline:
                    self.proc.kill()
                    self.proc.join()
                    return index, f"hung|no answer in {timeout:g} s", timeout, 0.0

    def close(self):
        if self.proc.is_alive():
            self.jobs.put(None)
            self.proc.join(timeout=10)
            if self.proc.is_alive():
                self.proc.kill()


# ----- command lines -----------------------------------------------------------------------------------
def _buffer_case() -> str:
    """A buffer_size whose floor (60 steps x 3 agents x 9 bytes an episode on 3m) fits the memory available
    and whose real size (about 25 KiB an episode) does not: refused where the buffer is made."""
    sys.path.insert(0, str(ROOT))
    from smaclite_dsr.train.config import available_memory

    return f"3m qmix --t-max 100 --no-progress --set buffer_size={available_memory() // (60 * 3 * 9) // 2}"


CLI_CASES = [  # {out}: a folder that must stay unwritten; {f}: the fixtures (a file, a FIFO, a folder)
    "3m qmix --t-max 300 --threads 100000", "3m qmix --threads 100000", "3m qmix --t-max " + "1" + "0" * 30,
    "3m qmix --dsr 1:100000000", "3m qmix --schedule 1:1000000:0.0001", "3m qmix --dsr 1:1e300",
    "3m qmix --dsr 1:1024", "3m qmix --dsr 2,,4", "3m qmix --dsr 3,", "3m qmix --dsr-per-type marine=1:100000000",
    "3m qmix --variant " + "v" * 5000, "3m qmix --variant ../../../escape", "3m qmix --variant a/b",
    "3m qmix --variant ..", "3m qmix --variant .hidden", "3m qmix --set buffer_size=1000000000000",
    "3m qmix --set torch_threads=100000", "3m qmix --set t_max=" + "9" * 40, "3m qmix --out {f}/afile/runs",
    "lbf-8x8-2p-2f-coop qmix --t-max 100 --no-progress --set test_generalisation=true", "BUFFER",
    "replay 3m --out {f}/afile/x.gif", "replay 3m --out {f}/dir.gif",
    "sweep {f}/seeds.yaml --list", "sweep {f}/grid.yaml --list", "sweep experiments/cpu-dilemma.yaml --seeds "
    "1000000000 --list", "sweep experiments/cpu-dilemma.yaml --workers -1", "sweep {f}/fifo.yaml --list",
    "compare 3m --methods qmix --seeds 1000000000 --t-max 100", "compare 3m --methods qmix --t-max 100 --workers 0",
    "compare 3m --methods qmix+dsr=1:100000000 --t-max 100",
    "/dev/zero qmix", "{f}/fifo.yaml qmix", "{f} qmix", "3m {f}/fifo.yaml", "3m /dev/zero",
    "{f}/merge.yaml qmix --set lr=-1", "{f}/map.yaml qmix", "{f}/maybe.yaml qmix",
]
"""Every one is to be refused in one line (the merge file loads: its case fails on lr, read after the scenario)."""


def _cli_fixtures(folder: Path) -> None:
    (folder / "afile").write_text("a file\n")
    (folder / "dir.gif").mkdir()
    os.mkfifo(folder / "fifo.yaml")
    (folder / "seeds.yaml").write_text("name: s\nseeds: 1000000000\ngroups:\n  - {scenarios: [3m], trainers: [qmix]}\n")
    (folder / "grid.yaml").write_text("name: g\nseeds: 10000\ngroups:\n  - {scenarios: [3m, 5m_vs_6m], "
                                      "trainers: [qmix]}\n")
    base = (ROOT / "scenarios" / "3m.yaml").read_text()
    (folder / "merge.yaml").write_text(base.replace(
        "allies:\n  - at: [9, 16]\n    units: {marine: 3}\nenemies:\n  - at: [23, 16]\n    units: {marine: 3}\n",
        "allies:\n  - &side {at: [9, 16], units: {marine: 3}}\nenemies:\n  - <<: *side\n    at: [23, 16]\n"))
    (folder / "map.yaml").write_text(base.replace("sight_range: 9", "sight_range: !!map [1, 2]"))
    (folder / "maybe.yaml").write_text(base.replace("sight_range: 9", "sight_range: !!bool maybe"))


def _run_header(line: str) -> bool:
    """The lines a training run prints as it starts (its folder and setting, the one-time kernel compile),
    before a refusal that needs the env's sizes (a buffer too large for memory)."""
    return line.startswith(("run ", "compiling the simulator's", "kernels compiled")) or (
        line.startswith("  ") and " | " in line)


def run_cli_cases(timeout: float) -> int:
    """Run CLI_CASES as processes; print the outcome counts and every case that was not a clear error."""
    folder = Path(tempfile.mkdtemp(prefix="smaclite-fuzz-cli-"))
    fixtures = folder / "f"
    fixtures.mkdir()
    _cli_fixtures(fixtures)
    outcomes: Counter = Counter()
    bad, slow, times = [], [], []
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    start_all = time.perf_counter()
    base = []
    for _ in range(3):  # what any answer costs here: a fresh process, the package's imports, `-h`
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "smaclite_dsr.cli", "-h"], capture_output=True, cwd=ROOT, env=env)
        base.append(time.perf_counter() - t0)
    base_s = sorted(base)[1]
    for i, case in enumerate(CLI_CASES):
        out = folder / f"out{i}"
        text = _buffer_case() if case == "BUFFER" else case
        argv = [a.format(f=fixtures) for a in text.split(" ")]
        if "--out" not in argv:
            argv += ["--out", str(out)]
        start = time.perf_counter()
        try:
            proc = subprocess.run([sys.executable, "-m", "smaclite_dsr.cli", *argv], capture_output=True, text=True,
                                  timeout=timeout, cwd=ROOT, env=env)
            seconds = time.perf_counter() - start
            lines = [ln for ln in proc.stderr.strip().splitlines() if not _run_header(ln)]
            if proc.returncode < 0:
                outcome, detail = "crashed", f"signal {-proc.returncode}"
            elif "Traceback (most recent call last)" in proc.stderr:
                outcome, detail = "traceback", lines[-1][:200] if lines else ""
            elif proc.returncode == 2 and len(lines) == 1 and lines[0].startswith("smaclite-train"):
                outcome, detail = "clear error", lines[0][:200]
            elif proc.returncode == 0:
                outcome, detail = "accepted", (lines or [""])[-1][:200]
            else:
                outcome, detail = "unclear", f"exit {proc.returncode}: " + " | ".join(lines)[-200:]
        except subprocess.TimeoutExpired:
            seconds, outcome, detail = timeout, "hung", f"no answer in {timeout:g} s"
        if outcome == "clear error" and out.exists():
            outcome, detail = "wrote files", f"{out} exists: {sorted(p.name for p in out.rglob('*'))[:5]}"
        outcomes[outcome] += 1
        times.append(seconds)
        shown = text if len(text) <= 70 else f"{text[:60]}...({len(text)} chars)"
        if outcome != "clear error":
            bad.append((shown, outcome, detail))
        if seconds > LIMIT_S:
            slow.append((shown, seconds))
        print(f"  {seconds:5.2f} s  {outcome:<11}  {shown}\n{'':22}{detail[:150]}", file=sys.stderr, flush=True)
    subprocess.run(["rm", "-rf", str(folder)], check=False)
    print(f"{len(CLI_CASES)} command lines, each a process (timeout {timeout:g} s), "
          f"{time.perf_counter() - start_all:.0f} s wall, on {len(os.sched_getaffinity(0))} cores")
    for outcome in ("clear error", "accepted", "unclear", "traceback", "crashed", "hung", "wrote files"):
        print(f"  {outcome:<17} {outcomes[outcome]:>6,}")
    print(f"  {'over 2 s':<17} {len(slow):>6,}  (slowest {max(times):.2f} s, median "
          f"{sorted(times)[len(times) // 2]:.2f} s; `smaclite-train -h` took {base_s:.2f} s here, median of 3)")
    for shown, outcome, detail in bad:
        print(f"  {shown}: {outcome}: {detail}")
    for shown, seconds in slow:
        print(f"  {shown}: {seconds:.2f} s")
    return 0 if not bad else 1


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", type=int, default=4000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=1, help="one (the default) on a shared machine")
    parser.add_argument("--timeout", type=float, default=20.0, help="seconds before a case counts as hung")
    parser.add_argument("--keep", metavar="DIR", help="copy the files of the bad cases here")
    parser.add_argument("--cli-timeout", type=float, default=60.0,
                        help="seconds before a command line counts as hung (a fresh process loads the package)")
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--no-cli", action="store_true", help="the scenario files only")
    which.add_argument("--cli-only", action="store_true", help="the command lines only")
    args = parser.parse_args()
    if args.cli_only:
        return run_cli_cases(args.cli_timeout)
    status = run_scenario_cases(args)
    return max(status, 0 if args.no_cli else run_cli_cases(args.cli_timeout))


def run_scenario_cases(args: argparse.Namespace) -> int:
    rng = random.Random(args.seed)
    folder = Path(tempfile.mkdtemp(prefix="smaclite-fuzz-scenarios-"))
    cases = []
    for i in range(args.cases):
        base, names, text = make_case(rng)
        path = folder / f"case{i:05d}-{base}.yaml"
        path.write_bytes(text.encode("utf-8", "surrogateescape"))
        cases.append((i, base, names, path))
    ctx = mp.get_context("fork")
    workers = [Worker(ctx) for _ in range(args.workers)]
    outcomes: Counter = Counter()
    by_class: dict[str, Counter] = {}
    slow, bad, peak, total_s, times = [], [], 0.0, 0.0, []
    start = time.perf_counter()
    pending = list(cases)
    done = 0
    while pending:  # one case per worker at a time, round robin (one worker: in order)
        batch, pending = pending[:len(workers)], pending[len(workers):]
        for w_index, (i, base, names, path) in enumerate(batch):
            w = workers[w_index]
            _, line, seconds, mb = w.run(i, str(path), args.timeout)
            if not w.proc.is_alive():
                workers[w_index] = Worker(ctx)
            outcome, detail = line.split("|", 1)
            outcomes[outcome] += 1
            for name in names.split("+"):
                by_class.setdefault(name, Counter())[outcome] += 1
            total_s += seconds
            peak = max(peak, mb)
            times.append((seconds, i, base, names, outcome))
            if seconds > LIMIT_S:
                slow.append((seconds, i, base, names, outcome, detail))
            if outcome not in ("clear error", "accepted, finite"):
                bad.append((i, base, names, outcome, detail))
            done += 1
        if done % 500 < len(workers):
            print(f"  {done:,}/{len(cases):,} cases, {time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)
    for w in workers:
        w.close()
    if args.keep:
        keep = Path(args.keep)
        keep.mkdir(parents=True, exist_ok=True)
        for i, *_ in bad + [(s[1],) for s in slow]:
            src = cases[i][3]
            (keep / src.name).write_bytes(src.read_bytes())
    for _, _, _, path in cases:
        path.unlink()
    folder.rmdir()

    print(f"{len(cases):,} mutated scenario files (seed {args.seed}) from {len(BASES)} shipped ones, "
          f"{time.perf_counter() - start:.0f} s wall, {total_s:.0f} s in cases")
    for outcome in ("clear error", "accepted, finite", "unclear error", "crashed", "hung"):
        print(f"  {outcome:<17} {outcomes[outcome]:>6,}")
    print(f"  {'over 2 s':<17} {len(slow):>6,}")
    print("the slowest cases: " + "; ".join(f"{i} ({base}, {names}, {outcome}) {s:.2f} s"
                                            for s, i, base, names, outcome in sorted(times, reverse=True)[:5]))
    print(f"  largest growth of resident memory during a case: {peak:.0f} MB")
    print("by mutation class (clear / accepted / other):")
    for name in sorted(by_class):
        c = by_class[name]
        other = sum(c.values()) - c["clear error"] - c["accepted, finite"]
        print(f"  {name:<10} {c['clear error']:>5,} / {c['accepted, finite']:>5,} / {other:>3,}")
    for i, base, names, outcome, detail in bad[:30]:
        print(f"  case {i} ({base}, {names}): {outcome}: {detail}")
    for seconds, i, base, names, outcome, detail in sorted(slow, reverse=True)[:30]:
        print(f"  case {i} ({base}, {names}): {seconds:.2f} s, {outcome} {detail}")
    return 0 if not bad and not slow else 1


if __name__ == "__main__":
    sys.exit(main())
