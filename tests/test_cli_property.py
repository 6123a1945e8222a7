"""The command line under hostile input, as a property (issue 53's class, not its examples): hypothesis draws a
subcommand, valid values for some of its flags and one hostile value (a number out of range or not finite,
a path through a file or under /proc, a name that would leave its folder or carries a terminal escape, a file
of another run, a method given twice), and every draw must be refused the CLI's way: one
`smaclite-train[ CMD]: error: ...` line, exit status 2, no traceback, in well under a second (in-process: the
modules are loaded; `test_a_refusal_from_a_fresh_process_takes_under_a_second` times fresh processes), and
nothing written anywhere: not in the folder named, not in the working folder, not beside either."""
from __future__ import annotations

import contextlib
import io
import os
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from smaclite_dsr.cli import main
from smaclite_dsr.train.config import resolve_config, run_dir_for
from smaclite_dsr.train.loop import resolve_sight, train

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENT = str(ROOT / "experiments" / "cpu-dilemma.yaml")

BAD_COUNTS = ["0", "-1", "-7", "1" + "0" * 30, "x", "1.5", "nan", "", "0x10", "1e3"]
BAD_SEEDS = [v for v in BAD_COUNTS if v != "0"] + [str(2 ** 64)]
BAD_FLOATS = ["nan", "inf", "-inf", "-1", "x", "1e400", ""]
ESCAPE = "\x1b[31mred"


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """A folder of fixtures: two tiny runs (QMIX and MAPPO on one LBF task), a file, a folder, a scratch folder
    that plays the working folder, and the out folder that must stay unwritten."""
    base = tmp_path_factory.mktemp("hostile")
    runs = base / "runs"
    made = {}
    for trainer in ("qmix", "mappo"):
        cfg = resolve_sight(resolve_config("lbf-8x8-2p-2f-coop", trainer, {"test_interval": 100, "test_episodes": 1,
                                                                             "log_interval": 100,
                                                                             "save_interval": 100},
                                           {"t_max": 200}))
        run_dir = run_dir_for(cfg, runs)
        train(cfg, run_dir, progress=False)
        made[trainer] = run_dir
    (base / "afile").write_text("a file\n")
    (base / "folder").mkdir()
    (base / "cwd").mkdir()
    return {"base": base, "qmix": made["qmix"], "mappo": made["mappo"],
            "model": sorted((made["mappo"] / "checkpoints").glob("model_*.pt"))[-1]}


def _paths(w) -> list[str]:
    """Output paths that cannot be written: empty, through a file, under /proc, a folder for a file, escapes."""
    b = w["base"]
    return ["", f"{b}/afile/x", "/proc/smaclite/x", f"{b}/o{ESCAPE}", f"{b}/" + "n" * 300 + "/x"]


def cases(w):
    """(argv, the folder it names for output) strategies: each argv holds exactly one hostile value."""
    out = str(w["base"] / "out")
    run = str(w["qmix"])
    names = ["", "..", "../escape", "a/b", ".hidden", ESCAPE, "v" * 300]
    training = st.one_of(
        st.tuples(st.sampled_from(["--t-max", "--threads", "--ucb-window"]), st.sampled_from(BAD_COUNTS)),
        st.tuples(st.just("--seed"), st.sampled_from(BAD_SEEDS)),
        st.tuples(st.sampled_from(["--ucb-c", "--cost-lambda"]), st.sampled_from(BAD_FLOATS)),
        st.tuples(st.just("--out"), st.sampled_from(_paths(w))),
        st.tuples(st.just("--variant"), st.sampled_from(names)),
        st.tuples(st.just("--dsr"), st.sampled_from(["", "1:1e300", "2,,4", "0,1", "nan", "-3", "1:100000000"])),
        st.tuples(st.just("--set"), st.sampled_from(["test_interval=-1", "lr=nan", "batch_size=0", "gamma=2",
                                                      "buffer_size=1000000000000", "nosuch=1", "seed=-1"])),
    ).map(lambda fv: ["lbf-8x8-2p-2f-coop", "qmix", *fv, *([] if fv[0] == "--out" else ["--out", out]),
                      "--t-max" if fv[0] != "--t-max" else "--seed", "10" if fv[0] != "--t-max" else "0"])
    names_as_scenario = st.sampled_from(["../scenarios/3m", "3m" + ESCAPE, "nosuch", "", "/dev/null",
                                         str(w["base"] / "folder"), str(w["base"] / "afile") + "/x.yaml"]).map(
        lambda s: [s, "qmix", "--out", out])
    evaluate = st.one_of(
        st.tuples(st.sampled_from(["--episodes", "--envs"]), st.sampled_from(BAD_COUNTS)),
        st.tuples(st.just("--seed"), st.sampled_from(BAD_SEEDS)),
        st.tuples(st.just("--sight"), st.sampled_from(BAD_FLOATS + ["0"])),
        st.tuples(st.just("--epsilon"), st.sampled_from(BAD_FLOATS + ["2"])),
        st.tuples(st.just("--gif"), st.sampled_from(_paths(w) + [f"{w['base']}/x.txt"])),
        st.tuples(st.just("--model"), st.sampled_from([str(w["model"]), str(w["base"] / "afile"), "/nonexistent.pt"])),
    ).map(lambda fv: ["eval", run, *fv])
    not_a_run = st.sampled_from([str(w["base"] / "folder"), str(w["base"] / "afile"), "/nonexistent"]).map(
        lambda r: ["eval", r])
    resume = st.sampled_from([["--t-max", "100"], ["--t-max", "0"], ["--seed", "3"], ["--set", "lr=1"],
                              ["--threads", "0"]]).map(lambda extra: ["--resume", run, *extra])
    replay = st.one_of(
        st.tuples(st.just("--fps"), st.sampled_from(BAD_COUNTS)),
        st.tuples(st.just("--sight"), st.sampled_from(BAD_FLOATS + ["0"])),
        st.tuples(st.just("--seed"), st.sampled_from(BAD_SEEDS)),
        st.tuples(st.just("--out"), st.sampled_from(_paths(w) + [str(w["base"] / "folder"), f"{out}/r.txt"])),
    ).map(lambda fv: ["replay", "3m", *fv] + ([] if fv[0] == "--out" else ["--out", f"{out}/r.gif"]))
    compare = st.one_of(
        st.tuples(st.sampled_from(["--seeds", "--t-max", "--workers"]), st.sampled_from(BAD_COUNTS)).map(
            lambda fv: [*fv, "--methods", "qmix"] + (["--t-max", "10"] if fv[0] != "--t-max" else [])),
        st.sampled_from(["", " ", "qmix,qmix", "qmix+dsr=", "qmix+cama", "nosuch", "qmix+dsr=0,1", "qmix+bogus",
                         "qmix+sight=nan", "qmix+dsr=3/6"]).map(lambda m: ["--methods", m, "--t-max", "10"]),
        st.sampled_from(_paths(w)).map(lambda p: ["--out", p, "--methods", "qmix", "--t-max", "10"]),
    ).map(lambda rest: ["compare", "3m", *rest] + ([] if "--out" in rest else ["--out", out]))
    demo = st.one_of(st.tuples(st.sampled_from(["--seeds", "--t-max", "--workers"]), st.sampled_from(BAD_COUNTS)),
                     st.tuples(st.just("--out"), st.sampled_from(_paths(w)))).map(
        lambda fv: ["demo", *fv] + ([] if fv[0] == "--out" else ["--out", out]))
    sweep = st.one_of(
        st.tuples(st.sampled_from(["--seeds", "--workers", "--cpus-per-run", "--retries"]),
                  st.sampled_from([v for v in BAD_COUNTS if v != "0"] + ["100000"])),
        st.tuples(st.sampled_from(["--scale", "--status-every", "--gpus-per-run"]), st.sampled_from(BAD_FLOATS)),
        st.tuples(st.just("--only"), st.sampled_from(["", " ", "no-such-run", "99999"])),
        st.tuples(st.sampled_from(["--out", "--results"]), st.sampled_from(_paths(w))),
        st.tuples(st.just("--set"), st.sampled_from(["t_max=-1", "t_max=nan", "torch_threads=2", "lr=-1"])),
    ).map(lambda fv: ["sweep", EXPERIMENT, *fv, "--list"] + ([] if fv[0] == "--out" else ["--out", out]))
    report = st.one_of(
        st.tuples(st.just("--out"), st.sampled_from(_paths(w))),
        st.tuples(st.just("--metric"), st.sampled_from(["bogus/x", "", ESCAPE])),
        st.tuples(st.just("--seeds"), st.sampled_from(BAD_COUNTS)),
    ).map(lambda fv: ["report", str(w["base"] / "runs"), *fv] + ([] if fv[0] == "--out" else ["--out", out]))
    no_folder = st.sampled_from([str(w["base"] / "afile"), "/nonexistent"]).map(lambda r: ["report", r, "--out", out])
    return st.one_of(training, names_as_scenario, evaluate, not_a_run, resume, replay, compare, demo, sweep, report,
                     no_folder)


def _tree(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def test_every_hostile_command_line_is_one_refusal_line_and_writes_nothing(world, monkeypatch):
    base = world["base"]
    monkeypatch.chdir(base / "cwd")
    before = _tree(base)

    @settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
    @given(cases(world))
    def check(argv):
        err = io.StringIO()
        start = time.perf_counter()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            status = main(argv)
        took = time.perf_counter() - start
        lines = err.getvalue().strip().splitlines()
        assert status == 2, (argv, err.getvalue())
        assert len(lines) == 1 and lines[0].startswith("smaclite-train") and ": error: " in lines[0], (argv, lines)
        assert "\x1b" not in lines[0], (argv, lines)  # an escape is shown escaped, never played
        assert took < 1.0, (argv, f"{took:.2f} s")
        assert _tree(base) == before, (argv, sorted(_tree(base) - before))

    check()


@pytest.mark.parametrize("argv", [
    ["eval", "/nonexistent", "--episodes", "1" + "0" * 100],
    ["replay", "3m", "--fps", "0"],
    ["sweep", EXPERIMENT, "--scale", "inf"],
    ["compare", "3m", "--methods", "qmix,qmix", "--t-max", "10"],
    ["3m", "qmix", "--out", "/proc/x"],
    ["demo", "--seeds", "1000000000"],
])
def test_a_refusal_from_a_fresh_process_takes_under_a_second(tmp_path, argv):
    """Before torch, numba or an env loads: the whole process (interpreter start included) under 1 s of CPU
    (the machine's other work does not count: wall time on an idle machine is in docs/reliability.md);
    `smaclite-train -h` alone takes about 0.4 s of it."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run([sys.executable, "-m", "smaclite_dsr.cli", *argv], cwd=tmp_path, capture_output=True,
                          text=True, env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"})
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
    assert cpu < 1.0, f"{argv}: {cpu:.2f} s of CPU"
    assert not any(tmp_path.iterdir())


def test_a_model_or_resume_file_of_another_run_is_refused_in_the_runs_terms(world, tmp_path, capsys):
    """Copied out of its run folder (so no config file tells), a MAPPO model given to a QMIX run is refused as
    it loads by the run it names, not by torch's size mismatch; a foreign resume file the same way."""
    shutil.copy(world["model"], tmp_path / world["model"].name)
    shutil.copy(f"{world['model']}.sha256", tmp_path / f"{world['model'].name}.sha256")
    assert main(["eval", str(world["qmix"]), "--model", str(tmp_path / world["model"].name)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "a checkpoint of another run (trainer 'mappo', learner 'ppo')" in err, err
    assert "size mismatch" not in err
    run = tmp_path / "run"
    shutil.copytree(world["qmix"], run)
    for f in (run / "checkpoints").glob("resume_*"):
        f.unlink()
    for f in (world["mappo"] / "checkpoints").glob("resume_*"):
        shutil.copy(f, run / "checkpoints" / f.name)
    assert main(["--resume", str(run), "--t-max", "5000", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "a checkpoint of another run (trainer 'mappo', learner 'ppo')" in err, err


def test_report_refuses_a_config_copied_from_another_run(world, tmp_path, capsys):
    folder = tmp_path / "runs" / "3m" / "qmix" / "seed0"
    shutil.copytree(world["qmix"], folder)  # an LBF run's files under a 3m folder
    assert main(["report", str(tmp_path / "runs")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "the config of a run of lbf-8x8-2p-2f-coop with qmix, in the folder of scenario " \
                                    "'3m', method 'qmix'" in err, err
    assert not (tmp_path / "runs" / "report").exists()
