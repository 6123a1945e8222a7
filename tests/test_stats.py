"""Statistics of final results (rliable): IQM, probability of improvement and performance profiles
against hand computations; the report's statistics section on known numbers."""
import numpy as np
import pytest

from smaclite_dsr.experiments import stats

REPS = 300  # enough for the properties asserted; the reports use stats.REPS


def test_iqm_is_the_mean_of_the_middle_half():
    est = stats.iqm([0.1, 0.5, 0.6, 0.7, 1.0], reps=REPS)
    assert est.value == pytest.approx(0.6)  # one run cut from each end of five
    eight = stats.iqm([0, 1, 2, 3, 4, 5, 6, 100], reps=REPS)
    assert eight.value == pytest.approx(np.mean([2, 3, 4, 5]))  # the outlier does not move it
    assert est.low <= est.value <= est.high and 0.1 <= est.low and est.high <= 1.0
    assert est.runs == 5 and est.meaningful
    before = np.random.get_state()[1].copy()
    assert stats.iqm([0.1, 0.5, 0.6, 0.7, 1.0], reps=REPS, seed=3) == stats.iqm([0.1, 0.5, 0.6, 0.7, 1.0], reps=REPS,
                                                                               seed=3)
    assert stats.iqm([0.1, 0.5, 0.6, 0.7, 1.0], reps=REPS, seed=4) != stats.iqm([0.1, 0.5, 0.6, 0.7, 1.0], reps=REPS,
                                                                               seed=3)
    np.testing.assert_array_equal(np.random.get_state()[1], before)  # numpy's global generator untouched


def test_probability_of_improvement_counts_pairs_and_ties():
    # 15 pairs: each 1.0 beats four and ties one (4.5 each), 0.9 beats four: 13 / 15
    est = stats.probability_of_improvement([1, 1, 0.9], [0.1, 0.5, 0.6, 0.7, 1.0], reps=REPS)
    assert est.value == pytest.approx(13 / 15)
    assert est.low <= est.value <= est.high <= 1.0 and est.runs == 3
    same = stats.probability_of_improvement([0.3, 0.4, 0.5], [0.3, 0.4, 0.5], reps=REPS)
    assert same.value == pytest.approx(0.5)
    assert stats.probability_of_improvement([1, 1, 1], [0, 0, 0], reps=REPS).value == 1.0
    # averaged over tasks: certain on the first, no difference on the second
    two = stats.probability_of_improvement([[1, 2], [1, 2]], [[0, 2], [0, 2]], reps=REPS)
    assert two.value == pytest.approx(0.75)


def test_few_seeds_say_their_intervals_mean_nothing():
    est = stats.iqm([0.3, 0.4], reps=REPS)
    assert not est.meaningful and "CI not meaningful" in est.text()
    assert stats.iqm([0.7], reps=REPS) == stats.Interval(0.7, 0.7, 0.7, 1)
    assert "CI not meaningful" not in stats.iqm([0.3, 0.4, 0.5], reps=REPS).text()
    assert stats.iqm([], reps=REPS).text() == "-"


def test_bad_scores_are_rejected():
    with pytest.raises(ValueError, match="finite"):
        stats.iqm([0.1, float("nan"), 0.3])
    with pytest.raises(ValueError, match="same tasks"):
        stats.probability_of_improvement([[1, 2]], [[1, 2, 3]])
    with pytest.raises(ValueError, match="shape"):
        stats.iqm(np.zeros((2, 2, 2)))


def test_performance_profiles():
    taus = np.array([0.0, 0.5, 0.95])
    p = stats.performance_profiles({"a": [0.1, 0.5, 0.6, 0.7, 1.0], "b": [1, 1, 0.9]}, taus=taus, reps=REPS)
    np.testing.assert_allclose(p["a"].fraction, [1.0, 0.6, 0.2])  # the share of runs strictly above tau
    np.testing.assert_allclose(p["b"].fraction, [1.0, 1.0, 2 / 3])
    assert np.all(p["a"].low <= p["a"].fraction) and np.all(p["a"].fraction <= p["a"].high)
    assert p["b"].runs == 3


def test_report_has_the_statistics_section(tmp_path):
    from smaclite_dsr.experiments.records import discover
    from smaclite_dsr.experiments.report import improvement_pairs, write_report
    from smaclite_dsr.experiments.settings import group
    from tests.test_experiments import fake_run

    for seed, v in enumerate([0.2, 0.4, 0.9]):
        fake_run(tmp_path, "8m_vs_9m", "qmix+sight=9", seed, v)
    for seed, v in enumerate([0.5, 0.7, 0.8]):
        fake_run(tmp_path, "8m_vs_9m", "qmix+sight=9+dsr", seed, v)
    fake_run(tmp_path, "8m_vs_9m", "qmix+schedule=3,6,9", 0, 0.1)
    assert improvement_pairs(["qmix+sight=9", "qmix+sight=9+dsr", "qmix+schedule=3,6,9"]) == [
        ("qmix+sight=9+dsr", "qmix+sight=9"), ("qmix+sight=9+dsr", "qmix+schedule=3,6,9")]
    report = write_report(group(discover(tmp_path)), tmp_path / "report", "t", expected_seeds=3)
    text = report.read_text()
    # P(dsr > fixed): 0.5 and 0.7 beat two of three, 0.8 beats two: 6 / 9
    assert "| qmix+sight=9+dsr | qmix+sight=9 | 0.667 [" in text
    assert "| qmix+schedule=3,6,9 | 0.100 [0.100, 0.100] (n=1 < 3: CI not meaningful) | 1 |" in text
    for png in ("8m_vs_9m_iqm.png", "8m_vs_9m_profiles.png", "8m_vs_9m_improvement.png"):
        assert (tmp_path / "report" / png).stat().st_size > 1000
    # over training: the test points after the first (here just the final one: the first is at step 50)
    assert "Mean win_rate over training" in text
    import csv
    early = [r for r in csv.DictReader((tmp_path / "report" / "statistics.csv").open())
             if r["score"] == "mean_over_training"]
    assert {r["method"]: float(r["iqm"]) for r in early}["qmix+sight=9+dsr"] == pytest.approx((0.5 + 0.7 + 0.8) / 3)
    rows = (tmp_path / "report" / "improvement.csv").read_text().splitlines()
    assert rows[0].startswith("scenario,metric,x,y,p") and len(rows) == 3


def test_report_shows_the_generalisation_test(tmp_path):
    import json

    import yaml

    from smaclite_dsr.experiments.records import discover
    from smaclite_dsr.experiments.report import write_report
    from smaclite_dsr.experiments.settings import group

    for method, gens in (("im_qatten", [0.1, 0.2, 0.3]), ("im_qatten+dsr", [0.4, 0.5, 0.6])):
        for seed, g in enumerate(gens):
            d = tmp_path / "dt-sz" / method / f"seed{seed}"
            d.mkdir(parents=True)
            (d / "config.yaml").write_text(yaml.safe_dump({"t_max": 100}))
            lines = [{"step": 50, "test/win_rate": 0.0, "test/gen_win_rate": 0.0},
                     {"step": 100, "test/win_rate": 0.9, "test/gen_win_rate": g}]
            (d / "metrics.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    text = write_report(group(discover(tmp_path)), tmp_path / "report", "t").read_text()
    assert "### dt-sz on its test sizes (generalisation)" in text
    results = (tmp_path / "report" / "results.md").read_text()  # a metric column tells the rows apart
    assert "| dt-sz | im_qatten | gen_win_rate | 0.200 ± 0.082 | 3 | complete |" in results
    assert "| dt-sz | im_qatten | win_rate | 0.900 ± 0.000 | 3 | complete |" in results
    assert "| im_qatten+dsr | im_qatten | 1.000 [" in text  # P(dsr > fixed) on the test sizes: every pair
    assert (tmp_path / "report" / "dt-sz_gen_curves.png").is_file()
    assert (tmp_path / "report" / "dt-sz_iqm_gen.png").is_file()


def test_report_gives_each_further_metric_its_own_statistics(tmp_path):
    from smaclite_dsr.experiments.records import discover
    from smaclite_dsr.experiments.report import write_report
    from smaclite_dsr.experiments.settings import group
    from tests.test_experiments import fake_run

    for seed, v in enumerate([0.2, 0.4, 0.9]):
        fake_run(tmp_path, "8m_vs_9m", "mappo+sight=21", seed, v)
    for seed, v in enumerate([0.5, 0.7, 0.8]):
        fake_run(tmp_path, "8m_vs_9m", "mappo+sight=21+dsr", seed, v)
    report = write_report(group(discover(tmp_path)), tmp_path / "report", "t",
                          metric=["test/return_mean", "test/win_rate"])
    text = report.read_text()
    main, further = text.split("### 8m_vs_9m: win_rate")
    assert "Interquartile mean of the final return_mean" in main  # the first metric leads
    assert "Interquartile mean of the final win_rate" in further
    # P(dsr > fixed) is 6 / 9 on either metric (the returns are the win rates times 20)
    assert "| mappo+sight=21+dsr | mappo+sight=21 | 0.667 [" in main
    assert "| mappo+sight=21+dsr | mappo+sight=21 | 0.667 [" in further
    for png in ("8m_vs_9m_win_rate_curves.png", "8m_vs_9m_iqm_win_rate.png", "8m_vs_9m_improvement_win_rate.png"):
        assert (tmp_path / "report" / png).stat().st_size > 1000
    results = (tmp_path / "report" / "results.md").read_text()
    assert "| 8m_vs_9m | mappo+sight=21 | return_mean | 10.000 ± 5.888 | 3 | complete |" in results
    assert "| 8m_vs_9m | mappo+sight=21 | win_rate | 0.500 ± 0.294 | 3 | complete |" in results
    metrics = {r.split(",")[1] for r in (tmp_path / "report" / "statistics.csv").read_text().splitlines()[1:]}
    assert metrics == {"return_mean", "win_rate"}


def test_mean_with_its_interval():
    est = stats.mean([0.1, 0.2, 0.6], reps=REPS)
    assert est.value == pytest.approx(0.3) and 0.1 <= est.low <= 0.3 <= est.high <= 0.6 and est.meaningful
    assert stats.mean([0.4], reps=REPS) == stats.Interval(0.4, 0.4, 0.4, 1)


def _curve_run(root, method, seed, points):
    import json

    d = root / "lbf-8x8-2p-2f-coop" / method / f"seed{seed}"
    d.mkdir(parents=True)
    (d / "config.yaml").write_text(f"t_max: {points[-1][0]}\n")
    (d / "metrics.jsonl").write_text("".join(json.dumps({"step": s, "test/return_mean": v}) + "\n" for s, v in points))
    (d / "done.json").write_text("{}")


def test_plateau_check_by_hand(tmp_path):
    from smaclite_dsr.experiments.records import discover
    from smaclite_dsr.experiments.report import plateau_lines
    from smaclite_dsr.experiments.settings import group

    steps = range(0, 4_000_001, 500_000)  # 0 to 4M: the window is the last 1M (3M, 3.5M, 4M)
    for seed, rise in enumerate([0.10, 0.20, 0.30]):  # a rise per 1M over the last 1M only, then level
        _curve_run(tmp_path, "rising", seed, [(s, 0.1 + (rise * (s - 3e6) / 1e6 if s >= 3e6 else 0.0)) for s in steps])
    for seed, wobble in enumerate([0.01, -0.01, 0.0]):
        _curve_run(tmp_path, "level", seed, [(s, 0.5 + (wobble if s % 1_000_000 else 0.0)) for s in steps])
    _curve_run(tmp_path, "short", 0, [(s, s / 1e6) for s in range(0, 400_001, 50_000)])  # half of 400k: 200k
    settings = {s.method: s for s in group(discover(tmp_path))}
    np.testing.assert_allclose(np.sort(settings["rising"].tail_slopes("test/return_mean", 1_000_000)),
                               [0.10, 0.20, 0.30])
    text = "\n".join(plateau_lines(list(settings.values()), "test/return_mean"))
    assert "| rising | 1,000,000 | 0.200 [" in text and "| 3 | still rising |" in text
    level = next(line for line in text.splitlines() if line.startswith("| level |"))
    assert "no clear trend (the interval covers 0)" in level
    assert "| short | 200,000 | 1.000 [1.000, 1.000] (n=1 < 3: CI not meaningful) | 1 | too few seeds to say |" in text


def test_statistics_say_which_seeds_have_not_finished(tmp_path):
    """A reference's run stopped part-way is compared by its last test point: the tables say so."""
    from smaclite_dsr.experiments.records import discover
    from smaclite_dsr.experiments.report import UNFINISHED_NOTE, write_report
    from smaclite_dsr.experiments.settings import group
    from tests.test_experiments import fake_run

    for seed, v in enumerate([0.2, 0.4, 0.9]):
        fake_run(tmp_path, "lbf-8x8-2p-2f-coop", "qmix+sight=8", seed, v)
        fake_run(tmp_path, "lbf-8x8-2p-2f-coop", "pymarlzooplus-qmix+sight=8", seed, v / 2,
                 done=seed != 1, t_max=100 if seed != 1 else 200)  # seed 1 stopped at half its budget
    settings = group(discover(tmp_path))
    assert {s.method: s.unfinished("test/win_rate") for s in settings} == {
        "qmix+sight=8": 0, "pymarlzooplus-qmix+sight=8": 1}
    text = write_report(settings, tmp_path / "report", "t", expected_seeds=3).read_text()
    assert "| pymarlzooplus-qmix+sight=8 | 0.250 [" in text and "| 3 (1 unfinished) |" in text
    pair = next(line for line in text.splitlines() if line.startswith("| qmix+sight=8 | pymarlzooplus-qmix+sight=8 |"))
    assert pair.endswith(" * |") and UNFINISHED_NOTE in text
    (tmp_path / "lbf-8x8-2p-2f-coop" / "pymarlzooplus-qmix+sight=8" / "seed1" / "done.json").write_text(
        '{"t_max": 200}')  # once it finishes, nothing is marked
    text = write_report(group(discover(tmp_path)), tmp_path / "report", "t", expected_seeds=3).read_text()
    assert "unfinished" not in text and UNFINISHED_NOTE not in text
