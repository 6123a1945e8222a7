"""Methods, the resumable runner, reports, and `smaclite-train compare` on tiny budgets."""
import json
import shutil
import subprocess
import sys

import numpy as np
import pytest
import yaml

from smaclite_dsr.cli import main
from smaclite_dsr.experiments.methods import paper_set, parse_method
from smaclite_dsr.experiments.records import discover
from smaclite_dsr.experiments.report import OWNED, write_report
from smaclite_dsr.experiments.runner import build_config, execute, run_all
from smaclite_dsr.experiments.runs import RunSpec, live_status, run_state
from smaclite_dsr.experiments.settings import group
from smaclite_dsr.experiments.tables import table_rows

TINY = (("hidden_dim", 8), ("batch_size", 2), ("buffer_size", 8), ("test_episodes", 4), ("test_interval", 200),
        ("save_interval", 200), ("log_interval", 200), ("test_parallel_envs", 2))


def test_timeout_terminal_switch_reaches_the_run_config():
    """`+timeout_terminal` is the run's timeout_as_terminal (EPyMARL's rule), on top of its other modifiers."""
    assert parse_method("qmix+sight=8+timeout_terminal").sets == {"timeout_as_terminal": True}
    cfg = build_config(RunSpec("lbf-8x8-2p-2f-coop", "qmix+sight=8+timeout_terminal", 0, 1000, ()))
    assert cfg.timeout_as_terminal is True and cfg.sight.ranges == (8.0,)
    assert build_config(RunSpec("lbf-8x8-2p-2f-coop", "qmix+sight=8", 0, 1000, ())).timeout_as_terminal is False


def test_bf16_switch_reaches_the_run_config():
    assert parse_method("qmix+sight=8+timeout_terminal+bf16").sets == {"timeout_as_terminal": True,
                                                                       "precision": "bfloat16"}
    cfg = build_config(RunSpec("lbf-8x8-2p-2f-coop", "qmix+sight=8+bf16", 0, 1000, ()))
    assert cfg.precision == "bfloat16" and cfg.sight.ranges == (8.0,)
    assert build_config(RunSpec("lbf-8x8-2p-2f-coop", "qmix+sight=8", 0, 1000, ())).precision == "float32"


def test_parse_methods():
    m = parse_method("im_qatten+cama")
    assert m.trainer == "im_qatten" and m.sets == {"cama_ranking": True} and m.mode == "fixed"
    assert parse_method("im_qatten+dsr").sight_spec("dynamic_team", 9).ranges == (3, 6, 9)
    assert parse_method("qmix+sight=21+dsr").sight_spec("combat", 9).ranges == (3, 6, 9, 12, 15, 18, 21)
    assert parse_method("qmix+dsr").sight_spec("lbf", 10).ranges == (2, 4, 6, 8, 10)
    assert parse_method("qmix+dsr").sight_spec("rware", 3).ranges == (1, 2, 3)
    assert parse_method("qmix+dsr=2,6,10").sight_spec("lbf", 10).ranges == (2, 6, 10)
    assert parse_method("qmix+schedule=2,4,6").sight_spec("lbf", 10).mode == "schedule"
    assert parse_method("qmix").sight_spec("combat", 9).ranges == (9,)
    assert paper_set("combat", 10) == (3, 6, 9, 10)
    with pytest.raises(ValueError, match="unknown modifier 'dsr2'"):
        parse_method("qmix+dsr2")
    with pytest.raises(ValueError, match="largest range"):
        parse_method("qmix+sight=9+dsr=3,6,12")
    c = parse_method("qmix+sight=10+dsr+ucb_c=0.5+ucb_window=1000")
    assert c.sets == {"sight.ucb_c": 0.5, "sight.ucb_window": 1000} and c.mode == "dsr" and c.sight == 10
    with pytest.raises(ValueError, match="need \\+dsr"):
        parse_method("qmix+ucb_c=1")
    with pytest.raises(ValueError, match="ucb_window=0: out of range"):
        parse_method("qmix+dsr+ucb_window=0")


def test_runner_skips_finished_continues_partial_and_reports_failures(tmp_path):
    ok = RunSpec("lbf-8x8-2p-2f-coop", "qmix+dsr", 0, 400, TINY)
    assert run_state(ok, tmp_path) == "new"
    first = execute(ok, tmp_path)
    assert first["state"] == "done" and run_state(ok, tmp_path) == "done"
    assert execute(ok, tmp_path)["state"] == "skipped"
    longer = RunSpec(ok.scenario, ok.method, 0, 800, TINY)
    assert run_state(longer, tmp_path) == "partial"  # a checkpoint at 400 to continue from
    again = execute(longer, tmp_path)
    assert again["state"] == "resumed"
    steps = [json.loads(line)["step"] for line in (ok.run_dir(tmp_path) / "metrics.jsonl").read_text().splitlines()]
    assert steps[0] < 400 < steps[-1] and steps[-1] >= 800 and steps == sorted(steps)
    bad = RunSpec("lbf-8x8-2p-2f-coop", "qmix", 1, 400, TINY + (("env_args.no_such_option", 1),))
    records = run_all([bad, RunSpec(ok.scenario, "qmix", 2, 200, TINY)], tmp_path, workers=1)
    assert records[0]["state"] == "failed" and "no_such_option" in records[0]["error"]
    assert records[1]["state"] == "done"  # the failure did not stop the other run


def fake_run(root, scenario, method, seed, finals, t_max=100, done=True):
    d = root / scenario / method / f"seed{seed}"
    d.mkdir(parents=True)
    (d / "config.yaml").write_text(yaml.safe_dump({"t_max": t_max}))
    lines = [{"step": 50, "test/return_mean": 0.0, "test/win_rate": 0.0},
             {"step": 100, "test/return_mean": finals * 20, "test/win_rate": finals}]
    (d / "metrics.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    if done:
        (d / "done.json").write_text(json.dumps({"t_max": t_max}))


def test_report_on_known_numbers(tmp_path):
    for seed, v in enumerate([0.2, 0.4, 0.9]):
        fake_run(tmp_path, "8m_vs_9m", "qmix", seed, v)
    fake_run(tmp_path, "8m_vs_9m", "qmix+dsr", 0, 0.5)
    fake_run(tmp_path, "8m_vs_9m", "qmix+dsr", 1, 0.7, done=False, t_max=200)  # still running
    settings = group(discover(tmp_path))
    rows = {r["method"]: r for r in table_rows(settings, "test/win_rate", expected_seeds=3)}
    assert rows["qmix"]["mean"] == pytest.approx(np.mean([0.2, 0.4, 0.9]))
    assert rows["qmix"]["std"] == pytest.approx(np.std([0.2, 0.4, 0.9]))
    assert rows["qmix"]["seeds"] == 3 and rows["qmix"]["status"] == "complete"
    assert rows["qmix+dsr"]["seeds"] == 2 and rows["qmix+dsr"]["status"] == "partial: 1 of 3 seeds finished"
    report = write_report(settings, tmp_path / "report", "test", expected_seeds=3)
    text = report.read_text()
    assert "| 8m_vs_9m | qmix | 0.500 ± 0.294 | 3 | complete |" in text
    assert (tmp_path / "report" / "8m_vs_9m_curves.png").stat().st_size > 1000
    assert (tmp_path / "report" / "results.csv").read_text().count("\n") == 3


def test_compare_command_writes_plots_and_table(tmp_path):
    sets = [f"{k}={v}" for k, v in TINY]
    out = subprocess.run([sys.executable, "-m", "smaclite_dsr.cli", "compare", "dt-sz",
                          "--methods", "im_qatten,im_qatten+cama,im_qatten+dsr", "--seeds", "1", "--t-max", "300",
                          "--out", str(tmp_path), "--workers", "2", "--set", *sets, "attn_embed_dim=16",
                          "hidden_dim=8", "hypernet_embed=16", "training_iters=1", "parallel_envs=2"],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    folder = tmp_path / "dt-sz" / "report"
    table = (folder / "results.md").read_text()
    for m in ("im_qatten", "im_qatten+cama", "im_qatten+dsr"):
        assert f"| dt-sz | {m} |" in table
    assert "win_rate" in table
    assert (folder / "dt-sz_curves.png").is_file() and (folder / "dt-sz_sight_ranges.png").is_file()
    cfg = yaml.safe_load((tmp_path / "dt-sz" / "im_qatten+cama" / "seed0" / "config.yaml").read_text())
    assert cfg["cama_ranking"] is True
    dsr = yaml.safe_load((tmp_path / "dt-sz" / "im_qatten+dsr" / "seed0" / "config.yaml").read_text())
    assert dsr["sight"]["mode"] == "dsr" and dsr["sight"]["ranges"] == [3.0, 6.0, 9.0]


def test_demo_prints_a_line_per_method_and_the_figures(tmp_path):
    out = subprocess.run([sys.executable, "-m", "smaclite_dsr.cli", "demo", "--seeds", "1", "--t-max", "1500",
                          "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    lines = out.stdout.splitlines()
    assert lines[0].startswith("smaclite-train compare lbf-8x8-2p-2f-coop --methods mappo+sight=2,")
    for method in ("mappo+sight=2", "mappo+sight=8", "mappo+sight=8+dsr"):
        line = next(line for line in lines if line.startswith(f"{method} ") and "final test return" in line)
        mean = float(line.split("final test return mean ")[1].split(" ")[0])
        iqm = float(line.split("; IQM ")[1].split(" ")[0])
        assert "over 1 seeds" in line and iqm == mean  # one seed: its final value, not the mean over training
        assert "not meaningful" in line
    curves = next(line for line in lines if line.startswith("learning curves: ")).split(": ", 1)[1]
    assert curves.endswith("lbf-8x8-2p-2f-coop_curves.png") and (tmp_path / "lbf-8x8-2p-2f-coop" / "report").is_dir()
    import pathlib
    assert pathlib.Path(curves).stat().st_size > 1000
    cfg = yaml.safe_load((tmp_path / "lbf-8x8-2p-2f-coop" / "mappo+sight=8+dsr" / "seed0" / "config.yaml").read_text())
    assert cfg["standardise_rewards"] is True and cfg["sight"]["ranges"] == [2.0, 4.0, 6.0, 8.0]


def test_live_status_of_a_running_run(tmp_path):
    assert live_status(tmp_path, 1000) == "starting"
    (tmp_path / "metrics.jsonl").write_text('{"step": 400, "test/return_mean": 0.25}\n{"step": 8')  # torn last line
    assert live_status(tmp_path, 1000) == "400/1,000 test return 0.250"
    (tmp_path / "metrics.jsonl").write_text('{"step": 900, "test/return_mean": 3.0, "test/win_rate": 0.5}\n')
    assert live_status(tmp_path, 1000) == "900/1,000 test win 0.50"


def test_rebuilt_report_removes_only_what_it_no_longer_writes(tmp_path):
    """A scenario dropped from the runs takes its figures, front and per-setting curves out of the
    report folder on the next build; a README beside the report, a file a note links and anything the
    list of written files points outside the folder survive."""
    runs, out = tmp_path / "runs", tmp_path / "report"
    for scenario, methods in (("lbf-10x10-4p-4f-coop", ("qmix+sight=10",)),
                              ("lbf-8x8-2p-2f-coop", ("qmix+sight=2", "qmix+sight=8"))):
        for method in methods:
            for seed, v in enumerate([0.2, 0.4]):
                fake_run(runs, scenario, method, seed, v)
                sight = {"ranges": [int(method.split("=")[1])]}  # a fixed range: a point of the front
                (runs / scenario / method / f"seed{seed}" / "config.yaml").write_text(
                    yaml.safe_dump({"t_max": 100, "sight": sight}))
    out.mkdir()
    (out / "README.md").write_text("the study")
    (out / "notes.md").write_text("by hand")
    (tmp_path / "outside.txt").write_text("not the report's")

    def build():
        assert main(["report", str(runs), "--out", str(out), "--note", "see [notes](notes.md)"]) == 0
        owned = set((out / OWNED).read_text().splitlines()[1:])
        files = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
        assert files == owned | {"README.md", "notes.md", OWNED}  # every file it wrote is listed, nothing else
        return owned

    first = build()
    small = {f for f in first if "lbf-8x8" in f}
    assert {"report.md", "results.md", "table1.md", "lbf-8x8-2p-2f-coop_front.csv",
            "settings/setting_lbf-8x8-2p-2f-coop-8s_qmix.png"} <= first and len(small) >= 6
    (out / OWNED).write_text((out / OWNED).read_text() + "../outside.txt\n")
    shutil.rmtree(runs / "lbf-8x8-2p-2f-coop")
    second = build()
    assert second == first - small and not any("lbf-8x8" in p.name for p in out.rglob("*"))
    assert (out / "settings").is_dir() and (tmp_path / "outside.txt").is_file()
    assert (out / "README.md").read_text() == "the study" and (out / "notes.md").read_text() == "by hand"
