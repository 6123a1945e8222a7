"""The one grammar of sight settings and the registry of controllers: every spelling parses through
`sight.grammar` and formats back; names of runs, method strings and config.yaml blocks that exist
(frozen in tests/data/committed_sight_names.json with the code before the grammar, commit 6164b1a)
come out the same; bad spellings are rejected by name; every registered controller builds."""
import argparse
import dataclasses
import json
from pathlib import Path

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from smaclite_dsr.cli.train_args import add_arguments
from smaclite_dsr.experiments import experiment_file, sweep
from smaclite_dsr.experiments.methods import agent_unit_types, parse_method
from smaclite_dsr.experiments.runner import RunSpec, build_config
from smaclite_dsr.scenario import load_scenario
from smaclite_dsr.sight import (
    CONTROLLERS,
    SightRequest,
    SightSpec,
    build_controller,
    check_ranges,
    format_sight,
    parse_sight,
    spec_from_cli,
)
from smaclite_dsr.sight.grammar import CLI_SPELLING, cli_modifiers, method_modifiers
from smaclite_dsr.sight.registry import setting_keys
from smaclite_dsr.train import config as config_mod

REPO = Path(__file__).resolve().parents[1]
FROZEN = json.loads((REPO / "tests" / "data" / "committed_sight_names.json").read_text())
CONSTANT_DEFAULTS = {k: getattr(cls(), k) for k, cls in setting_keys().items()}


def trimmed(block: dict) -> dict:
    """A sight block without the constants that sit at their defaults (old blocks list every controller's)."""
    return {k: v for k, v in block.items() if k not in CONSTANT_DEFAULTS or v != CONSTANT_DEFAULTS[k]}


# ----- what exists keeps its name -----------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(FROZEN["runs"]))
def test_committed_experiment_files_keep_their_run_names(name):
    runs = sweep.expand(experiment_file.load_experiment(REPO / "experiments" / name), check=False)
    assert [r.name for r in runs] == FROZEN["runs"][name]


def test_committed_methods_resolve_to_the_same_sight_block_and_variant():
    for key, frozen in FROZEN["sight"].items():
        scenario, method = key.split("|")
        scen = load_scenario(scenario)
        sets = {k[len("sight."):]: v for k, v in frozen["sets"] if k.startswith("sight.")}
        m = parse_method(method)
        spec = m.sight_spec(scen.kind, scen.sight_range, agent_unit_types(scen),
                            {**sets, **{k[len("sight."):]: v for k, v in m.sets.items() if k.startswith("sight.")}})
        assert (trimmed(spec.to_dict()), spec.variant()) == (frozen["block"], frozen["variant"]), key


def test_the_running_studys_cells_build_the_same_config():
    cells = sorted({"|".join(name.split("/")[:2]) for name in FROZEN["runs"]["table1-flagship.yaml"]})
    assert len(cells) == 9 and "lbf-10x10-4p-4f-coop|mappo+sight=10+dsr+controller=progress" in cells
    for key in cells:
        scenario, method = key.split("|")
        cfg = build_config(RunSpec(scenario, method, 0, 1000,
                                   tuple(tuple(x) for x in FROZEN["sight"][key]["sets"])))
        assert trimmed(cfg.sight.to_dict()) == FROZEN["sight"][key]["block"], key


NOT_METHODS = {"mappo+env_dsr", "overlapped", "synchronous"}
"""Labels in docs/results that are no method strings: EPyMARL's own runner, the overlap check's two modes."""


def test_committed_results_methods_still_parse():
    for study, rows in FROZEN["results"].items():
        for scenario, method in rows:
            if method not in NOT_METHODS:
                assert parse_method(method).label == method, (study, method)


@pytest.mark.parametrize("flags", sorted(FROZEN["cli"]))
def test_cli_forms_keep_their_folder_names(flags):
    spec = spec_from_cli(**json.loads(flags))
    assert (spec.variant(), trimmed(spec.to_dict())) == (FROZEN["cli"][flags]["variant"], FROZEN["cli"][flags]["block"])


OLD_BLOCK = """\
sight:
  mode: dsr
  ranges:
  - 2.0
  - 4.0
  - 6.0
  - 8.0
  - 10.0
  ucb_c: 2.0
  ucb_window: 5000
  controller: progress
  ducb_gamma: 0.999
  ts_sigma: 0.3
  exp3_gamma: 0.1
  exp3_alpha: 0.001
  halving_budget: 1000
  progress_window: 400
  progress_epsilon: 0.1
  rising_epsilon: 0.5
  rising_sigma: 0.003
  per_type: {}
  joint: false
  cost: none
  cost_lambda: 0.0
  cost_table: {}
"""
"""config.yaml's sight block as the code before the registry wrote it (the table1-flagship study's
lbf-10x10-4p-4f-coop/mappo+sight=10+dsr+controller=progress/seed0, a run that may be resumed)."""


def test_a_config_yaml_written_before_the_registry_loads_to_the_same_controller(tmp_path):
    cfg = build_config(RunSpec("lbf-10x10-4p-4f-coop", "mappo+sight=10+dsr+controller=progress", 0, 1000))
    data = cfg.to_dict()
    data["sight"] = yaml.safe_load(OLD_BLOCK)["sight"]
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    loaded = config_mod.load_run_config(tmp_path)
    assert loaded == cfg and loaded.sight.variant() == "dsr2-4-6-8-10_progress"
    ctl = build_controller(loaded.sight, 1.0, 1000, seed=3)
    assert type(ctl).__name__ == "LearningProgress" and (ctl.k, ctl.epsilon) == (400, 0.1)
    twin = build_controller(cfg.sight, 1.0, 1000, seed=3)
    for _ in range(50):  # the same choices, and the same checkpoint state, as the run's own controller
        d = ctl.select(0)
        assert twin.select(0) == d
        ctl.update(d, d / 10)
        twin.update(d, d / 10)
    assert json.dumps(ctl.state_dict(), sort_keys=True) == json.dumps(twin.state_dict(), sort_keys=True)


# ----- the grammar round-trips ------------------------------------------------------------------------
NUMBERS = st.one_of(st.integers(1, 30).map(float), st.floats(0.01, 100.0, allow_nan=False, allow_infinity=False))
SETS = st.lists(NUMBERS, min_size=1, max_size=6, unique=True).map(tuple)
GROUPS = st.lists(st.tuples(st.sampled_from(["marine", "medivac", "marauder", "agent0", "agent1", "stalker"]), SETS),
                  min_size=0, max_size=3, unique_by=lambda g: g[0]).map(tuple)
SETTING_VALUES = {"ucb_c": st.floats(0, 10), "ucb_window": st.integers(1, 10_000), "ducb_gamma": st.floats(0.5, 1),
                  "ts_sigma": st.floats(0.01, 2), "exp3_gamma": st.floats(0.01, 1), "exp3_alpha": st.floats(0, 0.9),
                  "halving_budget": st.integers(1, 5000), "progress_window": st.integers(2, 1000),
                  "progress_epsilon": st.floats(0, 1), "rising_epsilon": st.floats(0.01, 0.5),
                  "rising_sigma": st.floats(0, 1)}


def test_every_constant_has_a_strategy():
    assert set(SETTING_VALUES) == {"ucb_c", "ucb_window", *setting_keys()}


@st.composite
def requests(draw) -> SightRequest:
    kind = draw(st.sampled_from(["none", "fixed", "dsr", "dsr_type", "schedule"]))
    ranges = draw(st.none() | SETS) if kind == "dsr" else draw(SETS) if kind == "schedule" else None
    per_type = draw(GROUPS) if kind == "dsr_type" else None
    if kind == "fixed":
        sight = draw(NUMBERS)
    elif ranges:
        sight = draw(st.none() | st.just(max(ranges)))
    elif per_type:
        sight = draw(st.none() | st.just(max(d for _, r in per_type for d in r)))
    else:
        sight = draw(st.none() | NUMBERS) if kind in ("dsr", "dsr_type") else None
    options, settings_ = (), ()
    if kind in ("dsr", "dsr_type"):
        opts = {"joint": True} if kind == "dsr_type" and draw(st.booleans()) else {}
        if draw(st.booleans()):
            opts["controller"] = draw(st.sampled_from(list(CONTROLLERS)))
        if draw(st.booleans()):
            opts.update(cost=draw(st.sampled_from(["none", "range", "area", "table"])),
                        cost_lambda=draw(st.floats(0, 1)))
        keys = draw(st.lists(st.sampled_from(sorted(SETTING_VALUES)), unique=True, max_size=4))
        options = tuple(draw(st.permutations(list(opts.items()))))
        settings_ = tuple((k, draw(SETTING_VALUES[k])) for k in keys)
    mode = {"none": None, "dsr_type": "dsr"}.get(kind, kind)
    return SightRequest(sight=sight, mode=mode, ranges=ranges, per_type=per_type, options=options, settings=settings_)


@settings(max_examples=300, deadline=None)
@given(requests())
def test_parse_of_format_is_the_request(request):
    text = format_sight(request)
    parts = [p for p in text.split("+") if p]
    assert parse_sight(method_modifiers(parts, text)) == request
    assert format_sight(parse_sight(method_modifiers(parts, text))) == text


def test_the_cli_and_a_method_say_the_same_thing_in_one_grammar():
    cli = parse_sight(cli_modifiers(sight="21", per_type=["marine=3,6,21", "medivac=9"], joint=True, ucb_c=1.0,
                                    cost="area", cost_lambda=0.01), spelling=CLI_SPELLING)
    method = parse_method("qmix+sight=21+dsr_type=marine=3,6,21+dsr_type=medivac=9+joint+cost=area+lambda=0.01"
                          "+ucb_c=1").request
    assert cli == method
    assert format_sight(cli) == "sight=21+dsr_type=marine=3,6,21+dsr_type=medivac=9+joint+cost=area+lambda=0.01+ucb_c=1"


# ----- bad spellings are rejected by name -------------------------------------------------------------
@pytest.mark.parametrize("flags, message", [
    (dict(dsr="3,x,9"), r"--dsr: expected positive distinct numbers .* got '3,x,9'"),
    (dict(dsr="3,6,3"), r"--dsr: .*sight ranges must be distinct, got \[3.0, 6.0, 3.0\]"),
    (dict(dsr="21:1"), r"--dsr: expected .*, got '21:1' \(an interval is A:B or A:B:STEP with A <= B and STEP > 0"),
    (dict(schedule="0,2"), r"--schedule: .*positive and finite, got \[0.0, 2.0\]"),
    (dict(sight="abc"), r"--sight: expected one positive number \(e.g. 9\), got 'abc'"),
    (dict(sight="3,6"), r"--sight: expected one positive number \(e.g. 9\), got '3,6'"),
    (dict(sight="9", dsr="3,6,12"),
     r"--sight 9 with --dsr: the setting's sight 9 must be the set's largest range \(12\)"),
    (dict(per_type=["marine:3,6"]), r"--dsr-per-type: expected GROUP=D1,D2,.. .*got 'marine:3,6'"),
    (dict(per_type=["marine=3", "marine=6"]), r"--dsr-per-type: group marine is given twice"),
    (dict(dsr="3,6", controller="ucb"), r"--controller: expected one of swucb, ducb, .*, got 'ucb'"),
    (dict(dsr="3,6", cost="volume"), r"--sight-cost: expected one of none, range, area, table, got 'volume'"),
    (dict(dsr="3,6", cost="area", cost_lambda=-1.0), r"--cost-lambda: expected a number >= 0, got '-1.0'"),
    (dict(dsr="3,6", ucb_window=0), r"--ucb-window: out of range \(ucb_window must be a positive integer, got 0\)"),
    (dict(dsr="3,6", ucb_c=-1.0), r"--ucb-c: out of range \(ucb_c must be >= 0, got -1.0\)"),
    (dict(dsr="3,6", schedule="3,6"),
     r"give one of --dsr, --dsr-per-type or --schedule, not both \(--dsr and --schedule\)"),
    (dict(dsr="3,6", joint=True), r"--dsr-joint needs --dsr-per-type"),
])
def test_bad_cli_sight_flags_name_the_flag_value_and_expectation(flags, message):
    with pytest.raises(ValueError, match=message):
        spec_from_cli(**flags)


@pytest.mark.parametrize("method, message", [
    ("qmix+dsr=3,6+sight=9", r"method 'qmix\+dsr=3,6\+sight=9': sight 9 with dsr: the setting's sight 9 must be the "
                             r"set's largest range \(6\)"),
    ("qmix+dsr+controller=progress+progress_window=1",
     r"progress_window=1: out of range \(progress_window must be at least 2 episodes \(a slope needs two\), got 1\)"),
    ("qmix+dsr+halving_budget=x", r"halving_budget=x: expected an integer, got 'x'"),
    ("qmix+dsr_type=marine:3,6", r"dsr_type=marine:3,6: expected GROUP=D1,D2,.. \(a unit type or agent<i>"),
    ("qmix+dsr+rising_sigma=0.1", None),
    ("qmix+sight=9+schedule", r"schedule needs its ranges, e.g. schedule=2,4,6,8,10"),
    ("qmix+dsr+dsr_type", r"give one of dsr, dsr_type or schedule, not both \(dsr and dsr_type\)"),
    ("qmix+dsr+joint=1", r"unknown modifier 'joint=1'"),
    ("qmix+progress_window=50", r"need \+dsr or \+dsr_type"),
])
def test_bad_method_strings_name_the_part_value_and_expectation(method, message):
    if message is None:
        assert parse_method(method).sets == {"sight.rising_sigma": 0.1}
        return
    with pytest.raises(ValueError, match=message):
        parse_method(method)


@pytest.mark.parametrize("block, message", [
    ({"mode": "dsr", "ranges": [3.0, 6.0], "controller": "ducb", "ducb_gamma": 2.0},
     r"ducb_gamma must be in \(0, 1\], got 2.0"),
    ({"mode": "dsr", "ranges": [3.0, 6.0], "controller": "swucb", "halving_budget": 0},
     "halving_budget must be a positive number of episodes, got 0"),
    ({"mode": "dsr", "ranges": [3.0, 3.0]}, r"sight ranges must be distinct, got \[3.0, 3.0\]"),
    ({"mode": "dsr", "ranges": [3.0], "controller": "ucb"}, r"controller: expected one of swucb, .*got 'ucb'"),
    ({"mode": "dsr", "ranges": [3.0], "progres_window": 3}, r"unknown sight setting\(s\) \['progres_window'\]"),
])
def test_bad_sight_blocks_name_the_field(block, message):
    with pytest.raises(ValueError, match=message):
        SightSpec.from_flat(block)


def test_a_bad_sight_block_in_a_config_names_the_file_and_field(tmp_path):
    data = build_config(RunSpec("lbf-8x8-2p-2f-coop", "qmix+dsr", 0, 1000)).to_dict()
    data["sight"]["ducb_gamma"] = 1.5
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError, match=r"config.yaml: field 'sight': ducb_gamma must be in \(0, 1\], got 1.5"):
        config_mod.load_run_config(tmp_path)


# ----- one check of a range set ---------------------------------------------------------------------------
def test_one_function_checks_a_range_set():
    assert check_ranges([3, 6.0, 9]) == (3.0, 6.0, 9.0)
    assert check_ranges([9, 3], "--dsr", named=9, servable=9, scenario="lbf-8x8") == (9.0, 3.0)  # order is kept
    for values, kwargs, message in [
        ([], {}, "needs at least one range"), ([3, float("inf")], {}, "positive and finite"),
        ([3, -1], {}, "positive and finite"), ([3, 3], {}, "distinct"), (["x"], {}, "must be numbers"),
        ([3, 6], dict(named=3), r"the setting's sight 3 must be the set's largest range \(6\)"),
        ([3, 9, 12], dict(servable=8, scenario="lbf-8x8"), r"sight range\(s\) 9, 12 are above the maximum sight range "
                                                           r"8 of lbf-8x8")]:
        with pytest.raises(ValueError, match=message):
            check_ranges(values, "--dsr", **kwargs)
        with pytest.raises(ValueError, match=r"^--dsr: "):
            check_ranges(values, "--dsr", **kwargs)


# ----- the registry ---------------------------------------------------------------------------------------
OTHER_VALUES = {"ducb_gamma": 0.99, "ts_sigma": 0.6, "exp3_gamma": 0.2, "exp3_alpha": 0.01, "halving_budget": 2000,
                "progress_window": 800, "progress_epsilon": 0.2, "rising_epsilon": 0.25, "rising_sigma": 0.006}
"""A valid value other than the default, for each controller constant."""


def _cli_choices() -> list[str]:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    return next(a for a in parser._actions if "--controller" in a.option_strings).choices


@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_every_registered_controller_builds_from_its_settings(name):
    entry = CONTROLLERS[name]
    assert name in _cli_choices()
    assert dataclasses.is_dataclass(entry.settings)
    defaults = SightSpec("dsr", (3, 6, 9), controller=name)
    assert defaults.settings == entry.settings()
    ctl = build_controller(defaults, 20.0, 100, seed=1)
    assert type(ctl) is entry.cls and ctl.ranges == (3.0, 6.0, 9.0) and ctl.return_scale == 20.0
    d = ctl.select(0)
    ctl.update(d, 10.0)
    assert d in (3.0, 6.0, 9.0) and ctl.best() in (3.0, 6.0, 9.0)
    docs = config_mod.known_keys()
    base = SightSpec.from_flat({"mode": "dsr", "ranges": [3.0, 6.0], "controller": name})
    for f in dataclasses.fields(entry.settings):  # each constant: a --set key with its doc, and a folder letter
        assert docs[f"sight.{f.name}"].endswith(f"({name})")
        value = OTHER_VALUES[f.name]
        changed = SightSpec.from_flat({"mode": "dsr", "ranges": [3.0, 6.0], "controller": name, f.name: value})
        assert getattr(changed.settings, f.name) == value and build_controller(changed, 1.0, 100) is not None
        if f.name == "exp3_alpha":  # not in the folder name (as before the registry)
            assert changed.variant() == base.variant()
        else:
            assert changed.variant() == f"{base.variant()}{entry.settings.SHORT[f.name]}{value:g}"


def test_a_settings_object_of_another_controller_is_refused():
    with pytest.raises(ValueError, match="controller 'ducb' takes DUCBSettings, got ProgressSettings"):
        SightSpec("dsr", (3, 6), controller="ducb", settings=CONTROLLERS["progress"].settings())


# ----- the registries of mixers and learners ----------------------------------------------------------------
def test_every_registered_mixer_builds_and_each_learner_offers_the_mixers_that_read_what_it_has():
    import torch

    from smaclite_dsr.learners.configs import ImQattenConfig, QLearningConfig
    from smaclite_dsr.learners.registry import LEARNERS
    from smaclite_dsr.nets import agents, catalogue, critics, mixers
    from smaclite_dsr.nets.mixers import MIXERS, MixerDims

    dims, qs = MixerDims(n_agents=3, state_dim=12, n_entities=5, entity_dim=4), torch.ones(2, 7, 3)
    inputs = {"state": torch.zeros(2, 7, 12), "entities": torch.zeros(2, 7, 5, 4)}
    for name, entry in MIXERS.items():
        reads = catalogue.MIXERS[name]
        h = QLearningConfig() if reads == "state" else ImQattenConfig()
        mixer = mixers.build(name, dims, h)
        assert type(mixer) is entry.cls
        if reads == "state":
            assert mixer(qs, inputs["state"]).shape == (2, 7, 1)
    assert catalogue.mixer_names("state") == ["vdn", "qmix"]
    assert catalogue.mixer_names("entities") == ["attention_qmix", "qatten"]
    # the torch registries hold exactly the catalogue's names (each checks so at its import)
    assert (list(MIXERS), list(agents.AGENTS), list(critics.CRITICS)) == \
        (list(catalogue.MIXERS), list(catalogue.AGENTS), list(catalogue.CRITICS))
    with pytest.raises(RuntimeError, match=r"the agent registry has \['gru'\], the catalogue \['gru', 'mlp'\]"):
        catalogue.same_names("agent", {"gru": None}, catalogue.AGENTS)
    assert dict(QLearningConfig(mixer="qatten").check())["mixer"] == "one of vdn, qmix, null (IQL)"
    assert dict(ImQattenConfig(mixer="qmix").check())["mixer"] == "attention_qmix or qatten"
    assert QLearningConfig(mixer=None).check() == [] and ImQattenConfig(mixer="qatten").check() == []
    for name, entry in LEARNERS.items():  # each entry point names a learner of its config's family
        assert entry.config().check() == [] and hasattr(entry.cls, "from_env_info"), name
        assert entry.cls.from_env_info.__annotations__["cfg"] == entry.config.__name__
    assert config_mod.parse_config({"learner": "q_learning", "scenario": "3m", "trainer": "t"}, "x").algo == \
        QLearningConfig()
