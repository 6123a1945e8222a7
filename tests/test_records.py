"""Runs' compact records (config, metrics.jsonl, sight.jsonl, done.json): what the loop writes, a
report from records alone, and a sweep continued on an empty machine from its `--results` folder."""
import json
import shutil

import numpy as np
import pytest

from smaclite_dsr.cli import main
from smaclite_dsr.experiments.records import RECORD_FILES, copy_record, discover, is_finished
from smaclite_dsr.experiments.report import write_sweep_report
from smaclite_dsr.train.logger import read_metrics, read_sight_log

LBF = "lbf-8x8-2p-2f-coop"
TINY = ["--set", "hidden_dim=8", "batch_size=2", "buffer_size=8", "test_episodes=4", "test_parallel_envs=2",
        "test_interval=300", "save_interval=300", "log_interval=100"]
EXPERIMENT = f"""
name: rec
seeds: 2
overrides: {{hidden_dim: 8, batch_size: 2, buffer_size: 8, test_episodes: 4, test_parallel_envs: 2,
             test_interval: 200, save_interval: 200, log_interval: 100}}
groups:
  - name: g
    scenarios: [{LBF}]
    trainers: [qmix]
    variants: [sight=4, "dsr=2,4"]
    t_max: 400
"""


def test_sight_log_counts_every_training_episode_per_log_interval(tmp_path):
    assert main([LBF, "qmix", "--dsr", "2,4,6", "--t-max", "600", "--out", str(tmp_path), *TINY, "--no-progress"]) == 0
    run = tmp_path / LBF / "qmix" / "dsr2-4-6" / "seed0"
    log = read_sight_log(run)
    steps = [r["step"] for r in log]
    assert steps == sorted(steps) and len(log) >= 5  # one line per log interval of 100 steps (episodes of 50)
    assert sum(r["episodes"] for r in log) == read_metrics(run)[-1]["train/episodes"]
    for r in log:
        counts = {float(k): n for k, n in r["ranges"].items()}
        assert set(counts) <= {2.0, 4.0, 6.0} and sum(counts.values()) == r["episodes"]
        assert r["mean_range"] == pytest.approx(sum(d * n for d, n in counts.items()) / r["episodes"], abs=1e-4)
        assert r["mean_area"] == pytest.approx(sum(d * d * n for d, n in counts.items()) / r["episodes"], abs=1e-3)
        assert r["eval_range"] in (2.0, 4.0, 6.0)
    data = discover(tmp_path)[0]
    steps_, counts_ = data.range_counts()
    assert steps_.tolist() == steps and data.varied_range
    assert sum(int(c.sum()) for c in counts_.values()) == sum(r["episodes"] for r in log)


def _tables(folder):
    return {name: (folder / name).read_text() for name in ("results.csv", "table1.csv", "statistics.csv",
                                                            "improvement.csv")}


def test_sweep_continued_from_records_on_an_empty_out_runs_only_the_missing_runs(tmp_path, capsys):
    path = tmp_path / "rec.yaml"
    path.write_text(EXPERIMENT)
    results = tmp_path / "results"
    first = ["sweep", str(path), "--out", str(tmp_path / "machine1"), "--results", str(results), "--workers", "2",
             "--no-report"]
    assert main([*first, "--only", "*/seed0"]) == 0  # stopped part-way: seed 0 of both cells
    assert sorted(p.parent.name + "/" + p.name for p in results.glob(f"{LBF}/*/seed*")) == [
        "qmix+dsr=2,4/seed0", "qmix+sight=4/seed0"]
    for run in results.glob(f"{LBF}/*/seed0"):  # a record alone: no events, no checkpoints
        assert sorted(p.name for p in run.iterdir()) == sorted(RECORD_FILES) and is_finished(run, 400)
        assert sum(p.stat().st_size for p in run.iterdir()) < 50_000
    capsys.readouterr()
    # a new machine: nothing in its --out; only the runs without a record are run there
    second = ["sweep", str(path), "--out", str(tmp_path / "machine2"), "--results", str(results), "--workers", "2"]
    assert main(second) == 0
    err = capsys.readouterr().err
    assert err.count("done     #") == 2 and "2 done, 2 skipped" in err, err
    ran = sorted(p.relative_to(tmp_path / "machine2").as_posix()
                 for p in (tmp_path / "machine2").glob(f"{LBF}/*/seed*"))
    assert ran == [f"{LBF}/qmix+dsr=2,4/seed1", f"{LBF}/qmix+sight=4/seed1"]
    assert len(discover(results)) == 4 and all(r.finished for r in discover(results))
    assert json.loads((results / "sweep_rec.json").read_text())["runs"][-1]["state"] == "done"
    # and a third time: everything has its record, nothing runs
    assert main([*second, "--no-report"]) == 0
    assert "4 skipped" in capsys.readouterr().err


def test_report_on_records_alone_equals_report_on_the_run_folders(tmp_path):
    path = tmp_path / "rec.yaml"
    path.write_text(EXPERIMENT)
    runs = tmp_path / "runs"
    assert main(["sweep", str(path), "--out", str(runs), "--workers", "2", "--no-report"]) == 0
    records = tmp_path / "study" / "runs"  # a study's records, its report written beside them
    for run in discover(runs):
        copy_record(run.run_dir, records / run.run_dir.relative_to(runs))
    shutil.copy(runs / "sweep_rec.json", records / "sweep_rec.json")
    assert not list(records.glob("**/events.out.tfevents.*")) and not list(records.glob("**/*.pt"))
    full = write_sweep_report(runs, tmp_path / "full")
    alone = write_sweep_report(records, tmp_path / "study")
    assert _tables(full.parent) == _tables(alone.parent)
    assert (tmp_path / "study" / f"{LBF}_sight_ranges.png").is_file()
    a, b = (discover(runs)[1], discover(records)[1])
    assert a.sight_log == b.sight_log and np.array_equal(a.steps, b.steps)


def test_copy_record_never_leaves_a_half_copied_record_finished(tmp_path):
    src, dest = tmp_path / "src", tmp_path / "dest"
    src.mkdir()
    (src / "config.yaml").write_text("t_max: 10\n")
    (src / "metrics.jsonl").write_text('{"step": 10}\n')
    copy_record(src, dest)  # no done.json: copied, and not finished
    assert (dest / "metrics.jsonl").is_file() and not is_finished(dest, 10)
    (src / "done.json").write_text('{"t_max": 10}')
    copy_record(src, dest)
    assert is_finished(dest, 10) and not is_finished(dest, 11) and not list(dest.glob(".*.tmp"))
