"""Per-type DSR, other bandits and the sensing cost through the loop, the CLI, experiment methods
and reports, on tiny budgets, with every learner family."""
import json

import numpy as np
import pytest
import yaml

from smaclite_dsr.cli import main
from smaclite_dsr.experiments.figures import plot_sight_choices
from smaclite_dsr.experiments.front import front_rows, front_section
from smaclite_dsr.experiments.methods import parse_method
from smaclite_dsr.experiments.records import RunData, discover
from smaclite_dsr.experiments.runner import RunSpec, build_config, execute
from smaclite_dsr.experiments.settings import Setting, group
from smaclite_dsr.train.config import load_run_config
from smaclite_dsr.train.logger import read_metrics

TINY = ["--set", "batch_size=2", "buffer_size=20", "hidden_dim=8", "hypernet_embed=8", "mixing_embed_dim=8",
        "test_episodes=2", "test_parallel_envs=2", "test_interval=150", "log_interval=100", "save_interval=300",
        "--no-progress"]
EXTRA = {"qmix": [], "im_qatten": ["--set", "attn_embed_dim=8", "training_iters=1"],
         "mappo": ["--set", "batch_size=1", "buffer_size=1", "parallel_envs=2"]}
TINY_SETS = (("hidden_dim", 8), ("batch_size", 2), ("buffer_size", 8), ("test_episodes", 2), ("test_interval", 100),
             ("save_interval", 200), ("log_interval", 100), ("test_parallel_envs", 2))


@pytest.mark.parametrize("scenario, trainer, groups", [
    ("3s5z", "qmix", ["stalker=3,6", "zealot=6,9"]),
    ("dt-MMM", "im_qatten", ["marine=3,6", "marauder=6", "medivac=6,9"]),
    ("MMM2", "mappo", ["marine=3,9", "marauder=3,9", "medivac=9"]),
])
def test_per_type_dsr_runs_with_every_learner_family(tmp_path, scenario, trainer, groups):
    tiny = [x for x in TINY if trainer != "mappo" or x.split("=")[0] not in ("batch_size", "buffer_size",
                                                                             "hypernet_embed", "mixing_embed_dim")]
    assert main([scenario, trainer, "--dsr-per-type", *groups, "--t-max", "300", "--out", str(tmp_path), *tiny,
                 *EXTRA[trainer]]) == 0
    variant = "dsrtype_" + "_".join(g.replace("=", "").replace(",", "-") for g in groups)
    run = tmp_path / scenario / trainer / variant / "seed0"
    cfg = load_run_config(run)
    assert cfg.sight.groups == {g.split("=")[0]: tuple(float(x) for x in g.split("=")[1].split(",")) for g in groups}
    rows = read_metrics(run)
    names = [g.split("=")[0] for g in groups]
    assert all(f"sight/eval_range_{n}" in rows[-1] for n in names)
    assert all(rows[-1][f"sight/eval_range_{n}"] in cfg.sight.groups[n] for n in names)
    runs = discover(tmp_path)
    assert sorted(runs[0].sight_groups) == sorted(names)
    episodes = sum(r["episodes"] for r in runs[0].sight_log)
    for n in names:  # every training episode's choice per type, counted per log interval (sight.jsonl)
        steps, counts = runs[0].range_counts(n)
        assert sum(int(c.sum()) for c in counts.values()) == episodes and set(counts) <= set(cfg.sight.groups[n])
    # a per-agent mean range: between the smallest and the largest of the groups' choices
    means = np.array([r["mean_range"] for r in runs[0].sight_log])
    assert np.all(means >= min(cfg.sight.ranges)) and np.all(means <= max(cfg.sight.ranges))
    assert plot_sight_choices(group(runs), tmp_path / "choices.png").stat().st_size > 1000


def test_per_type_eval_and_joint_cost_controller(tmp_path, capsys):
    args = ["3s5z", "qmix", "--dsr-per-type", "stalker=3,9", "zealot=3,9", "--dsr-joint", "--sight-cost", "area",
            "--cost-lambda", "0.001", "--t-max", "300", "--out", str(tmp_path), *TINY]
    assert main(args) == 0
    run = tmp_path / "3s5z" / "qmix" / "dsrtype_stalker3-9_zealot3-9_joint_cost-area0.001" / "seed0"
    cfg = load_run_config(run)
    assert cfg.sight.joint and cfg.sight.cost == "area" and cfg.sight.cost_lambda == 0.001
    capsys.readouterr()
    assert main(["eval", str(run), "--episodes", "2", "--envs", "2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(out["sight_range"]) == {"stalker", "zealot"} and out["episodes"] == 2


def test_per_type_errors_name_the_group(tmp_path, capsys):
    assert main(["MMM2", "qmix", "--dsr-per-type", "zergling=3,6", "--out", str(tmp_path), "--no-progress"]) == 2
    assert "per-type sight group 'zergling': MMM2 has no such unit type" in capsys.readouterr().err
    assert main(["MMM2", "qmix", "--dsr-per-type", "marine=3,6", "--out", str(tmp_path), "--no-progress"]) == 2
    assert "which no per-type sight group names" in capsys.readouterr().err
    assert not any(tmp_path.rglob("config.yaml"))


@pytest.mark.parametrize("controller", ["ducb", "swts", "exp3", "halving", "progress", "rising"])
def test_other_controllers_train(tmp_path, controller):
    constant = {"progress": ("progress_window", 10, "k10"), "rising": ("rising_sigma", 0.5, "s0.5")}.get(controller)
    sets = ["--set", f"sight.{constant[0]}={constant[1]}"] if constant else []
    assert main(["lbf-8x8-2p-2f-coop", "qmix", "--dsr", "2:8:2", "--controller", controller, "--t-max", "300",
                 "--out", str(tmp_path), *TINY, *sets]) == 0
    run = next(tmp_path.rglob("config.yaml")).parent
    assert run.parent.name == f"dsr2-4-6-8_{controller}" + (constant[2] if constant else "")
    if constant:
        assert getattr(load_run_config(run).sight.settings, constant[0]) == constant[1]
    assert read_metrics(run)[-1]["sight/eval_range"] in (2, 4, 6, 8)


def test_config_round_trip_of_mappings(tmp_path):
    cfg = build_config(RunSpec("MMM2", "qmix+dsr_type+cost=table", 0, 100,
                               (("sight.cost_table", {3: 0.1, 6: 0.2, 9: 0.4}),)))
    assert cfg.sight.groups == {"marauder": (3, 6, 9), "marine": (3, 6, 9), "medivac": (3, 6, 9)}
    assert dict(cfg.sight.cost_table) == {3.0: 0.1, 6.0: 0.2, 9.0: 0.4}
    from smaclite_dsr.train.config import write_run_config

    write_run_config(cfg, tmp_path)
    saved = yaml.safe_load((tmp_path / "config.yaml").read_text())["sight"]
    assert saved["per_type"] == {"marauder": [3.0, 6.0, 9.0], "marine": [3.0, 6.0, 9.0], "medivac": [3.0, 6.0, 9.0]}
    assert load_run_config(tmp_path) == cfg
    (tmp_path / "config.yaml").write_text((tmp_path / "config.yaml").read_text().replace(
        "  per_type:\n    marauder:", "  per_type:\n    marauder: nine\n    other:"))
    with pytest.raises(Exception, match="per_type.marauder"):
        load_run_config(tmp_path)


def test_method_modifiers():
    m = parse_method("qmix+dsr_type=marine=3,6,9+dsr_type=medivac=6,9,12+joint")
    assert m.per_type == (("marine", (3, 6, 9)), ("medivac", (6, 9, 12))) and dict(m.options) == {"joint": True}
    spec = m.sight_spec("combat", 9)
    assert spec.joint and spec.ranges == (3, 6, 9, 12)
    auto = parse_method("mappo+dsr_type").sight_spec("dynamic_team", 9, ("marine", "marauder", "medivac"))
    assert auto.groups == {"marine": (3, 6, 9), "marauder": (3, 6, 9), "medivac": (3, 6, 9)}
    with pytest.raises(ValueError, match="needs unit types"):
        parse_method("qmix+dsr_type").sight_spec("lbf", 8, ())
    cost = parse_method("qmix+dsr+cost=range+lambda=0.01+controller=ducb").sight_spec("lbf", 8)
    assert cost.cost == "range" and cost.cost_lambda == 0.01 and cost.controller == "ducb"
    for bad, message in [("qmix+dsr+controller=ucb", "expected one of swucb"), ("qmix+dsr+lambda=x", "a number"),
                         ("qmix+joint", "need \\+dsr"), ("qmix+dsr_type=marine", "GROUP=D1,D2")]:
        with pytest.raises(ValueError, match=message):
            parse_method(bad)


def _run(method, seed, final, ranges, steps=None):
    """A run whose log intervals (one episode each, ending at `steps`) played `ranges`."""
    steps = np.arange(len(ranges)) * 10 if steps is None else steps
    log = [{"step": int(t), "episodes": 1, "mean_range": float(d), "mean_area": float(d) ** 2, "ranges": {f"{d:g}": 1}}
           for t, d in zip(steps, ranges)]
    return RunData("lbf", method, seed, None, 100, np.array([50, 100]),
                   {"test/return_mean": np.array([0.0, final])}, True, sight_log=log)


def test_front_on_known_numbers(tmp_path):
    settings = [
        Setting("lbf", "qmix+sight=2", [_run("qmix+sight=2", 0, 0.2, [2] * 4), _run("qmix+sight=2", 1, 0.4, [2] * 4)]),
        Setting("lbf", "qmix+sight=8", [_run("qmix+sight=8", 0, 0.5, [8] * 4)]),
        # the second half of training (steps >= 15) chose 4 and 6: mean range 5
        Setting("lbf", "qmix+dsr+cost=range+lambda=0.01", [_run("qmix+dsr+cost=range+lambda=0.01", 0, 0.6,
                                                                 [8, 8, 4, 6])]),
        Setting("lbf", "qmix+dsr+cost=range+lambda=0.1", [_run("qmix+dsr+cost=range+lambda=0.1", 0, 0.1,
                                                                [2, 2, 3, 3])]),
    ]
    rows = {r["method"]: r for r in front_rows(settings, "test/return_mean")}
    assert rows["qmix+sight=2"]["mean"] == pytest.approx(0.3) and rows["qmix+sight=2"]["std"] == pytest.approx(0.1)
    assert rows["qmix+dsr+cost=range+lambda=0.01"]["mean_range"] == 5.0
    assert rows["qmix+dsr+cost=range+lambda=0.01"]["mean_area"] == pytest.approx((16 + 36) / 2)
    assert rows["qmix+dsr+cost=range+lambda=0.1"]["lambda"] == 0.1
    # sight=8 (0.5 at d 8) is dominated by lambda=0.01 (0.6 at d 5), lambda=0.1 (0.1 at d 3) by
    # sight=2 (0.3 at d 2)
    assert {m: r["on_front"] for m, r in rows.items()} == {
        "qmix+sight=2": True, "qmix+sight=8": False, "qmix+dsr+cost=range+lambda=0.01": True,
        "qmix+dsr+cost=range+lambda=0.1": False}
    lines = front_section(list(rows.values()), tmp_path, "lbf")
    assert (tmp_path / "lbf_front.png").stat().st_size > 1000 and (tmp_path / "lbf_front.csv").is_file()
    assert any("| qmix+sight=8 | none | 0 | 8.00 | 64.0 | 0.500 ± 0.000 | 1 |  |" in x for x in lines)
    assert front_rows(settings[2:3], "test/return_mean") != []  # a cost alone is enough for a front
    assert front_rows(settings[:1], "test/return_mean") == []   # one fixed range: nothing to trade


def test_each_trainer_gets_its_own_front_and_pairs(tmp_path):
    """A scenario run with two learners: QMIX's ranges are traded against QMIX's, MAPPO's against
    MAPPO's; a weak learner's best range stays on its own front, and DSR is not compared across learners."""
    from smaclite_dsr.experiments.report import by_trainer, improvement_pairs, write_report

    finals = {"qmix+sight=2": 0.1, "qmix+sight=10": 0.0, "mappo+sight=2": 0.4, "mappo+sight=10": 0.3}
    settings = [Setting("lbf", m, [_run(m, 0, v, [float(m.split("=")[1])] * 4)]) for m, v in finals.items()]
    assert [(len(g), name) for g, name in by_trainer(settings, "lbf")] == [(2, "lbf_qmix"), (2, "lbf_mappo")]
    assert {r["method"]: r["on_front"] for r in front_rows(by_trainer(settings, "lbf")[0][0], "test/return_mean")} \
        == {"qmix+sight=2": True, "qmix+sight=10": False}
    text = write_report(settings, tmp_path, "two learners", metric="test/return_mean").read_text()
    assert "### lbf_qmix: the cost of seeing" in text and "### lbf_mappo: the cost of seeing" in text
    assert "| qmix+sight=2 | none | 0 | 2.00 | 4.0 | 0.100 ± 0.000 | 1 | yes |" in text
    assert (tmp_path / "lbf_qmix_front.png").is_file() and (tmp_path / "lbf_mappo_front.csv").is_file()
    methods = ["qmix+sight=10", "qmix+sight=10+dsr", "mappo+sight=2", "mappo+sight=10+dsr",
               "mappo+sight=10+dsr+controller=progress"]
    assert improvement_pairs(methods) == [
        ("qmix+sight=10+dsr", "qmix+sight=10"), ("mappo+sight=10+dsr", "mappo+sight=2"),
        ("mappo+sight=10+dsr+controller=progress", "mappo+sight=2"),
        ("mappo+sight=10+dsr+controller=progress", "mappo+sight=10+dsr")]


def test_report_draws_the_front_from_real_runs(tmp_path):
    for method in ("qmix+sight=2", "qmix+sight=8", "qmix+dsr=2,8+cost=range+lambda=0.05"):
        assert execute(RunSpec("lbf-8x8-2p-2f-coop", method, 0, 200, TINY_SETS), tmp_path)["state"] == "done"
    assert main(["report", str(tmp_path), "--metric", "test/return_mean"]) == 0
    text = (tmp_path / "report" / "report.md").read_text()
    assert "the cost of seeing" in text and (tmp_path / "report" / "lbf-8x8-2p-2f-coop_front.png").is_file()
    front = (tmp_path / "report" / "lbf-8x8-2p-2f-coop_front.csv").read_text()
    assert "qmix+sight=8" in front and ",range,0.05," in front


def test_per_type_dsr_is_compared_with_shared_dsr():
    from smaclite_dsr.experiments.report import improvement_pairs

    assert improvement_pairs(["mappo+dsr", "mappo+dsr_type", "mappo+sight=9"]) == [
        ("mappo+dsr", "mappo+sight=9"), ("mappo+dsr_type", "mappo+sight=9"), ("mappo+dsr_type", "mappo+dsr")]


def test_ours_are_compared_with_a_reference_implementations_runs_of_the_same_trainer_and_range():
    from smaclite_dsr.experiments.methods import reference_of
    from smaclite_dsr.experiments.report import improvement_pairs

    assert reference_of("pymarlzooplus-qmix+sight=8") == ("pymarlzooplus", "qmix+sight=8")
    assert reference_of("qmix+sight=8") is None
    methods = ["qmix+sight=8+timeout_terminal", "qmix+sight=8", "qmix+sight=4", "qmix+sight=8+dsr", "vdn+sight=8",
               "pymarlzooplus-qmix+sight=8", "mappo+sight=8", "pymarlzooplus-mappo+sight=8"]
    assert improvement_pairs(methods) == [
        ("qmix+sight=8+dsr", "qmix+sight=8+timeout_terminal"), ("qmix+sight=8+dsr", "qmix+sight=8"),
        ("qmix+sight=8+dsr", "qmix+sight=4"),
        ("qmix+sight=8+timeout_terminal", "pymarlzooplus-qmix+sight=8"), ("qmix+sight=8", "pymarlzooplus-qmix+sight=8"),
        ("mappo+sight=8", "pymarlzooplus-mappo+sight=8")]


def test_bfloat16_runs_are_compared_with_their_float32_twins_and_not_across():
    from smaclite_dsr.experiments.report import improvement_pairs

    methods = ["qmix+sight=10", "qmix+sight=10+dsr", "qmix+sight=10+bf16", "qmix+sight=10+dsr+bf16"]
    assert improvement_pairs(methods) == [
        ("qmix+sight=10+dsr", "qmix+sight=10"), ("qmix+sight=10+dsr+bf16", "qmix+sight=10+bf16"),
        ("qmix+sight=10+bf16", "qmix+sight=10"), ("qmix+sight=10+dsr+bf16", "qmix+sight=10+dsr")]


def test_range_shares_leave_no_bin_empty_when_intervals_end_late():
    from smaclite_dsr.experiments.figures import range_shares

    # two runs logging every 20k steps; the second's intervals end a little late (on an episode end)
    a = (np.array([20000, 40000, 60000]), {2.0: np.array([10, 0, 0]), 4.0: np.array([0, 10, 10])})
    b = (np.array([20000, 40464, 60317]), {2.0: np.array([10, 10, 0]), 4.0: np.array([0, 0, 10])})
    values, centres, share = range_shares([a, b])
    assert values == [2.0, 4.0] and len(centres) == 3
    np.testing.assert_allclose(share, [[1.0, 0.5, 0.0], [0.0, 0.5, 1.0]])


def test_other_controllers_are_compared_with_the_papers_dsr():
    from smaclite_dsr.experiments.report import improvement_pairs

    methods = ["mappo+sight=10+dsr", "mappo+sight=10+dsr+controller=rising", "mappo+schedule=2,4,6,8,10",
               "mappo+sight=6"]
    assert improvement_pairs(methods) == [
        ("mappo+sight=10+dsr", "mappo+schedule=2,4,6,8,10"), ("mappo+sight=10+dsr", "mappo+sight=6"),
        ("mappo+sight=10+dsr+controller=rising", "mappo+schedule=2,4,6,8,10"),
        ("mappo+sight=10+dsr+controller=rising", "mappo+sight=6"),
        ("mappo+sight=10+dsr+controller=rising", "mappo+sight=10+dsr")]


def test_rising_constants_reach_the_run_from_settings():
    cfg = build_config(RunSpec("lbf-10x10-4p-2f-coop", "mappo+sight=10+dsr+controller=progress", 0, 1000,
                               (("sight.progress_window", 50), ("sight.progress_epsilon", 0.2))))
    assert (cfg.sight.controller, cfg.sight.settings.progress_window,
            cfg.sight.settings.progress_epsilon) == ("progress", 50, 0.2)
    assert cfg.sight.ranges == (2, 4, 6, 8, 10) and cfg.sight.variant() == "dsr2-4-6-8-10_progressk50e0.2"
    cfg = build_config(RunSpec("lbf-10x10-4p-2f-coop", "mappo+sight=10+dsr+controller=rising", 0, 1000,
                               (("sight.rising_sigma", 0.5),)))
    assert (cfg.sight.controller, cfg.sight.settings.rising_sigma) == ("rising", 0.5)


def test_compare_splits_methods_around_range_sets():
    from smaclite_dsr.cli.compare_args import split_methods

    assert split_methods("mappo, mappo+dsr=3,6,9,mappo+dsr_type=marine=3,6+dsr_type=medivac=6,9+joint") == [
        "mappo", "mappo+dsr=3,6,9", "mappo+dsr_type=marine=3,6+dsr_type=medivac=6,9+joint"]
