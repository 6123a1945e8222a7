"""The training CLI explains itself: help forms, a finished run left alone on --resume, the final step
logged once, and the warning of a long run."""
from __future__ import annotations

import dataclasses
import subprocess
import sys
import time

import pytest
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

from smaclite_dsr.cli import SUBCOMMANDS, main
from smaclite_dsr.paths import known_trainers
from smaclite_dsr.train import config as config_mod
from smaclite_dsr.train.loop import train
from smaclite_dsr.train.progress import Progress, duration
from smaclite_dsr.validate import ConfigError

LBF = "lbf-8x8-2p-2f-coop"
TINY = ["--set", "batch_size=4", "--set", "buffer_size=50", "--set", "hidden_dim=16", "--set", "mixing_embed_dim=8",
        "--set", "hypernet_embed=16", "--set", "test_episodes=4", "--set", "test_parallel_envs=2",
        "--set", "test_interval=200", "--set", "log_interval=100", "--set", "save_interval=300", "--no-progress"]


def test_top_level_help_shows_the_train_form_trainers_and_subcommands(capsys):
    assert main(["-h"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: smaclite-train SCENARIO TRAINER [options]")
    assert "--resume RUN_DIR" in out and "Examples" in out and "smaclite-train 8m_vs_9m qmix" in out
    assert all(f"  {name} " in out for name in SUBCOMMANDS)
    trainers = known_trainers()
    assert "im_qatten" in trainers and f"({', '.join(trainers)})" in " ".join(out.split())


@pytest.mark.parametrize("scenario, anneal, ranges", [("5m_vs_6m", 50000, "[9.0]"), (LBF, 200000, "[8.0]")])
def test_scenario_trainer_help_lists_every_key_with_its_value(capsys, scenario, anneal, ranges):
    assert main([scenario, "qmix", "-h"]) == 0
    lines = capsys.readouterr().out.splitlines()
    values = dict(line.strip().split("  ")[0].split(" = ", 1) for line in lines if " = " in line and
                  line.startswith("  ") and not line.startswith("  smaclite-train"))
    cfg = config_mod.resolve_config(scenario, "qmix")
    for f in dataclasses.fields(cfg.algo):
        assert f.name in values, f.name
    assert values["epsilon_anneal_time"] == str(anneal) and values["t_max"] == "2050000"
    assert values["sight.ranges"] == ranges and values["mixer"] == "qmix"


def test_help_for_an_unknown_scenario_says_why(capsys):
    assert main(["nowhere", "qmix", "-h"]) == 0
    assert "cannot list the settings of qmix on nowhere: unknown scenario 'nowhere'" in capsys.readouterr().out


def test_a_misspelt_scenario_or_trainer_is_answered_before_torch_loads():
    """The names are checked with the scenario and trainer files alone; the message is the one the full
    config check gives (`resolve_config`), and nothing heavy has been imported when it is printed."""
    code = """
import sys
from smaclite_dsr.cli import main
rcs = [main(["nowhere", "qmix", "--seed", "3"]), main(["3m", "qmox"]), main(["missing.yaml", "qmix"])]
print(rcs, [m for m in ("torch", "numba", "lbforaging", "rware") if m in sys.modules])
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "[2, 2, 2] []", out.stderr[-2000:]
    lines = out.stderr.splitlines()
    with pytest.raises(ConfigError) as scenario_error:
        config_mod.resolve_config("nowhere", "qmix", [], {})
    with pytest.raises(ConfigError) as trainer_error:
        config_mod.resolve_config("3m", "qmox", [], {})
    assert lines == [f"smaclite-train: error: {scenario_error.value}", f"smaclite-train: error: {trainer_error.value}",
                     "smaclite-train: error: missing.yaml: no such scenario file"]



def test_help_and_a_bad_setting_are_answered_before_torch_loads():
    """`-h`, an unknown `--set` key, a bad value, a bad sight flag, no TRAINER, and a `--resume` with a flag
    it cannot change or of no run folder are all answered from the config alone (`cli.train_args`), with
    the run's own messages, and nothing heavy has been imported; nor
    by each subcommand's `-h` or a missing option of `compare` (their arguments live apart from their
    runs, and a report reads records: `experiments.plans`, not the sweep's runner)."""
    code = """
import contextlib, io, sys
from smaclite_dsr.cli import main
out = io.StringIO()
with contextlib.redirect_stdout(out), contextlib.suppress(SystemExit):
    main(["-h"])
for command in ("report", "sweep", "compare", "eval", "demo"):
    with contextlib.redirect_stdout(out), contextlib.suppress(SystemExit):
        main([command, "-h"])
with contextlib.suppress(SystemExit):
    main(["compare", "3m", "--t-max", "100"])
rcs = [main(["3m", "qmix", "--set", "lrr=1"]), main(["3m", "qmix", "--set", "lr=-1"]),
       main(["3m", "qmix", "--dsr", "2,x"]), main(["3m", "mappo", "--set", "critic_type=v"]), main(["3m"]),
       main(["--resume", "nowhere/seed0", "--seed", "3"]), main(["--resume", "nowhere/seed0"])]
print(rcs, "subcommands (smaclite-train SUBCOMMAND -h for each)" in out.getvalue(),
      [c for c in ("report", "sweep", "compare", "eval", "demo") if f"usage: smaclite-train {c}" not in out.getvalue()],
      [m for m in ("torch", "numba", "pymunk", "lbforaging", "rware") if m in sys.modules])
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "[2, 2, 2, 2, 2, 2, 2] True [] []", out.stderr[-2000:]
    lines = out.stderr.splitlines()
    missing = lines.index("smaclite-train compare: error: the following arguments are required: --methods")
    assert not any(line.startswith("usage:") for line in lines)  # argparse's refusal too is the one line
    lines = lines[missing + 1:]
    assert lines[0].startswith("smaclite-train: error: --set lrr: no such setting; settable keys: agent, ")
    assert lines[1] == "smaclite-train: error: --set lr: field 'lr': expected a positive number, got -1.0"
    assert lines[2].startswith("smaclite-train: error: --dsr: expected positive distinct numbers")
    assert lines[3] == ("smaclite-train: error: --set critic_type: field 'critic_type': expected one of "
                        "['ac_critic', 'cv_critic'], got 'v'")
    assert lines[4].startswith("smaclite-train: error: give a SCENARIO and a TRAINER")
    assert lines[5] == ("smaclite-train: error: --resume continues a run with its own config.yaml; drop --seed "
                        "(only --t-max, --device, --threads and --no-progress may change)")
    assert lines[6] == "smaclite-train: error: nowhere/seed0: not a run folder (no config.yaml)"

def _snapshot(run_dir):
    return {str(p.relative_to(run_dir)): (p.stat().st_mtime_ns, p.read_bytes())
            for p in sorted(run_dir.rglob("*")) if p.is_file()}


def test_resume_of_a_finished_run_changes_nothing_and_final_step_is_logged_once(tmp_path, capsys):
    # RWARE episodes always run to their limit: with it at 50, an episode ends, and a summary is due,
    # exactly at t_max = 300, where the loop also writes its final summary
    assert main(["rware-tiny-2ag", "qmix", "--out", str(tmp_path), *TINY, "--t-max", "300", "--sight", "2",
                 "--set", "env_args.episode_limit=50"]) == 0
    run = tmp_path / "rware-tiny-2ag" / "qmix" / "sight2" / "seed0"
    events = EventAccumulator(str(run))
    events.Reload()
    speeds = events.Scalars("train/steps_per_sec")
    steps = [s.step for s in speeds]
    assert len(steps) == len(set(steps)) and steps[-1] == 300  # every summary once, the last at the end
    assert all(s.value > 0 for s in speeds)
    before = _snapshot(run)
    capsys.readouterr()
    assert main(["--resume", str(run), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "is finished: its last checkpoint is at step" in out and "nothing to do" in out
    assert _snapshot(run) == before  # no new config.yaml, checkpoint or event file
    cfg = config_mod.load_run_config(run)
    result = train(cfg, run, resume=True, progress=False)  # the API leaves it alone too
    assert _snapshot(run) == before and "test/return_mean" in result


def test_a_long_run_is_announced_from_its_measured_speed(capsys):
    slow = Progress(10_000_000, warmup_s=0.0, measure_s=0.2)
    slow.update(0)
    slow.steady(10)  # the learner's first update
    slow.update(10)
    time.sleep(0.25)
    slow.update(50)  # ~200 steps/s: about 14 hours
    err = capsys.readouterr().err
    assert slow.estimate_s > 3600 and "note: at the measured" in err and "h" in err.split("about ")[1]
    quick = Progress(1_000, warmup_s=0.0, measure_s=0.2)
    quick.update(0)
    quick.steady(0)
    time.sleep(0.25)
    quick.update(500)
    assert quick.estimate_s is not None and quick.estimate_s < 3600 and "note:" not in capsys.readouterr().err


def test_duration_format():
    assert [duration(s) for s in (45, 750, 3 * 3600 + 5 * 60 + 20)] == ["45s", "12m30s", "3h05m"]
