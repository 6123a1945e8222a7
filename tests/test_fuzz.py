"""Property tests (hypothesis): a scenario file with fuzzed fields either loads and plays a step with
finite values, or is refused with a `ConfigError` naming the file; fuzzed actions either step the
env or are refused with a `ValueError` naming what is wrong. Never another exception, never a hang.
Then the cases of issue 12, each with the field its error must name; the hostile YAML of issue 24 (deep
nesting, alias bombs, recursive aliases, huge strings and numbers), each refused within 2 s naming the
file and the bound; and issue 24's classes as properties (hostile files and huge API counts), each case a
clear error or a finite episode within 2 s and 500 MB. `benchmarks/fuzz_scenarios.py` runs thousands."""
import copy
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import smaclite_dsr
from smaclite_dsr import validate
from smaclite_dsr.scenario import load_scenario, scenario_path
from smaclite_dsr.validate import ConfigError, load_yaml

BASES = {name: load_yaml(scenario_path(name)) for name in
         ("3m", "3s5z", "MMM2", "dt-sz", "dt-MMM", "lbf-8x8-2p-2f-coop", "rware-tiny-2ag")}
FOLDER = Path(tempfile.mkdtemp(prefix="smaclite-fuzz-"))
VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 40), st.integers(-2 ** 70, 2 ** 70),
    st.floats(allow_nan=True, allow_infinity=True), st.floats(1e-300, 1e-30),
    st.sampled_from([1e308, -1e308, 1e17, 1e30, 0, 0.0, -1, 1000, 10 ** 9, 10 ** 30, "combat", "marine", []]),
    st.text(max_size=6), st.lists(st.one_of(st.integers(-2, 12), st.floats(-1e3, 1e3)), max_size=5),
    st.dictionaries(st.sampled_from(["marine", "zealot", "hp", "x", "size"]), st.integers(-2, 2000), max_size=2),
)


def _paths(node, prefix=()):
    """Every place in a YAML tree a value can be put: each leaf and each container."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _get(tree, path):
    for key in path:
        tree = tree[key]
    return tree


def _value_for(original):
    """Anything, or (mostly, for a number) the original scaled: near-valid files reach the env."""
    if isinstance(original, (int, float)) and not isinstance(original, bool):
        scaled = st.sampled_from([0, 0.5, 0.9, 1.5, 2, 10, -1, 1e6]).map(
            lambda k: type(original)(original * k) if isinstance(original, float) else int(original * k))
        return st.one_of(scaled, scaled, scaled, VALUES)
    return VALUES


def _put(tree, path, value):
    node = tree
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def _write(data, name="fuzzed.yaml"):
    path = FOLDER / name
    path.write_text(yaml.safe_dump(data, allow_unicode=True))
    return path


def _one_step(path):
    env = smaclite_dsr.make_vec_env(str(path), 2, seed=0)
    obs, state = env.reset()
    avail = env.get_avail_actions()
    assert avail.any(axis=-1).all(), "an agent with no available action"
    actions = (np.random.default_rng(0).random(avail.shape) * avail).argmax(-1)
    rewards, terminated, infos = env.step(actions)
    for name, x in (("obs", obs), ("state", state), ("rewards", rewards), ("next obs", env.get_obs())):
        assert np.isfinite(x).all(), f"{path.name}: non-finite {name}"
    env.close()


@settings(max_examples=300, deadline=10_000, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(base=st.sampled_from(sorted(BASES)), data=st.data())
def test_fuzzed_scenario_files_load_and_step_or_fail_clearly(base, data):
    tree = copy.deepcopy(BASES[base])
    for _ in range(data.draw(st.integers(1, 2), label="edits")):
        paths = [p for p in _paths(tree) if p]
        where = data.draw(st.sampled_from(paths), label="field")
        if data.draw(st.booleans(), label="delete") and len(where) == 1:
            del tree[where[0]]
        else:
            _put(tree, where, data.draw(_value_for(_get(tree, where)), label="value"))
    path = _write(tree)
    try:
        load_scenario(path)
    except ConfigError as exc:
        assert str(path) in str(exc)
        event("refused")
        return
    event("loaded")
    _one_step(path)


@pytest.fixture(scope="module")
def env3m():
    env = smaclite_dsr.make_vec_env("3m", 2, seed=0)
    env.reset()
    return env


ACTIONS = st.one_of(
    st.lists(st.lists(st.integers(-2 ** 66, 2 ** 66), min_size=0, max_size=4), min_size=0, max_size=3),
    st.lists(st.lists(st.integers(-1, 10), min_size=3, max_size=3), min_size=2, max_size=2),
    st.lists(st.lists(st.one_of(st.floats(allow_nan=True), st.booleans(), st.text(max_size=2), st.none()),
                      min_size=3, max_size=3), min_size=2, max_size=2),
    st.integers(), st.text(max_size=3), st.none(), st.floats(),
)


@settings(max_examples=150, deadline=2_000, suppress_health_check=[HealthCheck.function_scoped_fixture],
          derandomize=True)
@given(actions=ACTIONS)
def test_fuzzed_actions_step_or_are_refused_clearly(env3m, actions):
    avail = env3m.get_avail_actions()
    try:
        arr = np.asarray(actions)
        valid = (arr.shape == (2, 3) and arr.dtype.kind in "iu"
                 and bool(np.all((arr >= 0) & (arr < env3m.n_actions)))
                 and bool(np.take_along_axis(avail, np.clip(arr, 0, env3m.n_actions - 1)[..., None], -1).all()))
    except (ValueError, OverflowError):
        valid = False
    try:
        env3m.step(actions)
    except ValueError as exc:
        assert not valid, f"valid actions {actions} refused: {exc}"
        assert "action" in str(exc)
        return
    assert valid, f"invalid actions {actions!r} accepted"


# ----- the cases of issue 12 ------------------------------------------------------------------------
def _edited(base, changes):
    tree = copy.deepcopy(BASES[base])
    for path, value in changes.items():
        _put(tree, path, value)
    return _write(tree, f"{base}-case.yaml")


@pytest.mark.parametrize("base,changes,message", [
    ("3m", {("kind",): ["combat"]}, r"field 'kind': expected one of .*got \['combat'\]"),
    ("3m", {("allies", 0, "units", "marine"): 1_000_000_000}, r"field 'allies\[0\]\.units\.marine': expected an "
                                                              r"integer <= 64"),
    ("3m", {("enemies",): [{"at": [23, 16], "units": {"marine": 40}}, {"at": [20, 16], "units": {"marine": 40}}]},
     r"field 'enemies\[1\]\.units\.marine': expected at most 64 units in all the enemies"),
    ("dt-sz", {("groups", 0, "size"): [3, 1000]}, r"field 'groups\[0\]\.size': expected \[min, max\] integers .*<= 32"),
    ("dt-sz", {("train_sizes",): [3, 1000]},
     r"field 'train_sizes': expected a non-empty list of team sizes in 1\.\.32"),
    ("3m", {("units",): {"marine": {"attacks": 10 ** 30}}},
     r"field 'units\.marine\.attacks': expected an integer <= 16"),
    ("3m", {("units",): {"marine": {"hp": 1e308}}}, r"field 'units\.marine\.hp': expected a number <= 1e\+06"),
    ("3m", {("units",): {"marine": {"radius": 1e-200}}}, r"field 'units\.marine\.radius': expected a number >= 0\.05"),
    ("3m", {("units",): {"marine": {"damage": 10 ** 400}}}, r"field 'units\.marine\.damage': expected a finite number, "
                                                            r"got an integer of 1329 bits"),
    ("3m", {("map", "size"): [1e17, 1e17]}, r"field 'map\.size': expected a positive width and height of at most 1024"),
    ("3m", {("episode_limit",): 10 ** 12}, r"field 'episode_limit': expected an integer <= 100000"),
    ("dt-sz", {("test_sizes",): [3, 4, 9]}, r"field 'test_sizes': expected team sizes that the groups can make .*make "
                                           r"no team of 9\)"),
    ("lbf-8x8-2p-2f-coop", {("field_size",): 10 ** 6}, r"field 'field_size': expected sides of 3 to 128 cells"),
    ("rware-tiny-2ag", {("column_height",): 10 ** 5}, r"field 'column_height': expected an integer <= 128"),
])
def test_issue_cases_name_the_file_and_the_field(base, changes, message):
    path = _edited(base, changes)
    with pytest.raises(ConfigError, match=message) as err:
        load_scenario(path)
    assert str(err.value).startswith(str(path))


def test_duplicate_yaml_keys_are_rejected_with_both_lines(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text(scenario_path("3m").read_text().replace("episode_limit: 60",
                                                            "episode_limit: 60\nepisode_limit: 70"))
    with pytest.raises(ConfigError, match=r"dup.yaml: duplicate key 'episode_limit' on line \d+ \(first given on "
                                          r"line \d+\)"):
        load_scenario(path)
    nested = tmp_path / "nested.yaml"
    nested.write_text(scenario_path("3m").read_text().replace("units: {marine: 3}", "units: {marine: 3, marine: 4}"))
    with pytest.raises(ConfigError, match="duplicate key 'marine'"):
        load_scenario(nested)
    trainer = tmp_path / "t.yaml"
    trainer.write_text("lr: 0.1\nlr: 0.2\n")
    from smaclite_dsr.train.config import resolve_config

    with pytest.raises(ConfigError, match=r"t.yaml: duplicate key 'lr' on line 2 \(first given on line 1\)"):
        resolve_config("3m", str(trainer))


# ----- the cases of issue 24: hostile YAML, answered within 2 s ---------------------------------------
def _bomb(levels, fan=10):
    """A "billion laughs": anchors &l0..&l<levels-1>, each a list of `fan` aliases of the one before."""
    lines = ["name: bomb", "l0: &l0 [" + ", ".join(["lol"] * fan) + "]"]
    lines += [f"l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * fan) + "]" for i in range(1, levels)]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("name,text,message", [
    ("deep", "a: " + "[" * 500 + "]" * 500 + "\n",
     r"YAML nested deeper than 64 levels \(the bound, aliases expanded\), at line 1"),
    ("deep-map", "".join("  " * i + f"k{i}:\n" for i in range(200)) + "  " * 200 + "x: 1\n",
     r"nested deeper than 64 levels .* at line 65"),
    ("laughs", _bomb(10), r"more than 20,000 YAML nodes once aliases are expanded \(the bound\), at line 6"),
    ("laughs6", _bomb(6), r"more than 20,000 YAML nodes once aliases are expanded"),
    ("tall-chain", "l0: &l0 [x]\n" + "".join(f"l{i}: &l{i} [*l{i - 1}]\n" for i in range(1, 100)),
     r"nested deeper than 64 levels \(the bound, aliases expanded\), at line 64"),
    ("recursive", "name: r\nx: &x [1, *x]\n", r"alias \*x at line 2 refers to a node that contains it"),
    ("digits", "name: d\nepisode_limit: " + "9" * 5000 + "\n",
     r"field 'episode_limit' \(line 2\): expected !!int: an integer \(of at most 4,300 digits\)"),
    ("timestamp", "name: t\nepisode_limit: !!timestamp x\n",
     r"field 'episode_limit' \(line 2\): expected !!timestamp: a date"),
    ("huge", "name: h\ndescription: " + "x" * 5_000_000 + "\n", r"5,000,022 bytes, over the bound of 1,048,576 "
                                                               r"bytes \(1 MiB\)"),
])
def test_hostile_yaml_is_refused_fast_naming_the_file_and_the_bound(tmp_path, name, text, message):
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    start = time.perf_counter()
    with pytest.raises(ConfigError, match=message) as err:
        load_scenario(path)
    assert time.perf_counter() - start < 2.0
    assert str(err.value).startswith(f"{path}: ")


def test_a_long_string_loads_fast_and_files_are_not_copied_without_overrides(tmp_path, monkeypatch):
    path = tmp_path / "long.yaml"
    path.write_text(scenario_path("3m").read_text().replace('description: "3 marines against 3 marines (SMAC, easy)"',
                                                            "description: " + "x" * 1_000_000))
    start = time.perf_counter()
    assert len(load_scenario(path).description) == 1_000_000
    assert time.perf_counter() - start < 2.0  # the pure-Python scanner took 7 s
    monkeypatch.setattr(validate, "_deepcopy", lambda value: pytest.fail("copied with nothing to override"))
    assert load_scenario("3m").name == "3m"
    with pytest.raises(pytest.fail.Exception, match="copied with nothing to override"):
        load_scenario("3m", episode_limit=50)  # an override does copy (the file's data stays as read)


def test_an_alias_bomb_in_a_set_override_is_refused(capsys):
    from smaclite_dsr.cli import main

    bomb = "[" + ", ".join(["&a [x, x, x, x, x, x, x, x, x, x]"] + ["*a"] * 3000) + "]"
    assert main(["3m", "qmix", "--set", f"env_args.junk={bomb}", "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "--set env_args.junk: more than 20,000 YAML nodes" in err and "Traceback" not in err
    assert main(["3m", "qmix", "--set", "lr=\udcff", "--no-progress"]) == 2  # a byte that is not UTF-8
    err = capsys.readouterr().err
    assert "--set lr: not UTF-8 text (character 1 cannot be encoded)" in err and "Traceback" not in err


def test_the_pure_python_loader_gives_the_same_answers():
    """Without libyaml (PyYAML built without it), the same bounds hold and the shipped files load."""
    code = ("import yaml; del yaml.CSafeLoader\n"
            "from smaclite_dsr import validate\n"
            "from smaclite_dsr.scenario import load_scenario\n"
            "assert validate._BaseLoader is yaml.SafeLoader\n"
            "assert load_scenario('3s5z').name == '3s5z'\n"
            "try:\n    validate.parse_yaml('[' * 500 + ']' * 500)\n"
            "except validate.ConfigError as exc:\n    print(exc)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "YAML nested deeper than 64 levels" in out.stdout


# ----- issue 24's classes as a property: a clear error or a finite episode, in 2 s and 500 MB -----------
SLOT = "__SLOT__"
DEEP = st.builds(lambda k, o: o * k + "1" + {"[": "]", "{a: ": "}"}[o] * k, st.integers(1, 5000),
                 st.sampled_from(["[", "{a: "]))
HUGE_STRINGS = st.builds(lambda n, c: '"' + c * n + '"', st.sampled_from([1, 100, 10_000, 1_000_000, 1_100_000]),
                         st.sampled_from(["x", "é"]))
HUGE_NUMBERS = st.one_of(st.integers(1, 6000).map(lambda n: "9" * n), st.integers(-2 ** 80, 2 ** 80).map(str),
                         st.floats().map(repr),
                         st.sampled_from(["1e309", "-.inf", ".nan", "-0.0", "0x7fffffffffffffff"]))
COUNTS = st.one_of(st.integers(-3, 200), st.integers(-2 ** 70, 2 ** 70),
                   st.sampled_from([31, 32, 33, 63, 64, 65, 127, 128, 129, 1023, 1024, 1025, 100_000, 2 ** 63]))


def _hostile_bomb(levels, fan):
    """Anchors to put before the file, and the alias of the largest (what a field refers to)."""
    lines = ["lol0: &l0 [" + ", ".join(["lol"] * fan) + "]"]
    lines += [f"lol{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * fan) + "]" for i in range(1, levels)]
    return "\n".join(lines) + "\n", f"*l{levels - 1}"


def _status_mb(field):
    with open("/proc/self/status") as fh:
        return next(int(line.split()[1]) for line in fh if line.startswith(field)) / 1024


def _within_2s_and_500mb(run):
    """Run `run()`; fail if it took over 2 s or raised the resident memory more than 500 MB (Linux's
    VmHWM, reset first; no memory check where that cannot be reset)."""
    before = _status_mb("VmRSS:")
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        measured = True
    except OSError:
        measured = False
    start = time.perf_counter()
    try:
        return run()
    finally:
        seconds = time.perf_counter() - start
        assert seconds < 2.0, f"took {seconds:.2f} s"
        if measured:
            assert _status_mb("VmHWM:") - before < 500, f"grew by {_status_mb('VmHWM:') - before:.0f} MB"


def _episode(path_or_name, n_envs=2, **kwargs):
    """Up to 20 steps of random available actions (or the episode's end), all values finite."""
    env = smaclite_dsr.make_vec_env(str(path_or_name), n_envs, seed=0, **kwargs)
    rng = np.random.default_rng(0)
    values = list(env.reset())
    for _ in range(20):
        avail = env.get_avail_actions()
        assert avail.any(axis=-1).all(), "an agent with no available action"
        rewards, terminated, _ = env.step((rng.random(avail.shape) * avail).argmax(-1))
        values += [rewards, env.get_obs(), env.get_state()]
        if terminated.all():
            break
    env.close()
    assert all(np.isfinite(v).all() for v in values), "a non-finite observation, state or reward"


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
          derandomize=True)
@given(base=st.sampled_from(sorted(BASES)), data=st.data())
def test_hostile_scenario_files_fail_clearly_or_play_within_2s_and_500mb(base, data):
    tree = copy.deepcopy(BASES[base])
    kind = data.draw(st.sampled_from(["deep", "bomb", "string", "number", "count"]), label="class")
    places = [p for p in _paths(tree) if p]
    if kind == "count":
        ints = [p for p in places if isinstance(_get(tree, p), int) and not isinstance(_get(tree, p), bool)]
        _put(tree, data.draw(st.sampled_from(ints), label="field"), data.draw(COUNTS, label="count"))
        prefix, snippet = "", None
    elif kind == "bomb":
        prefix, snippet = _hostile_bomb(data.draw(st.integers(2, 12), label="levels"),
                                        data.draw(st.integers(2, 10), label="fan"))
        if data.draw(st.booleans(), label="unused"):
            snippet = None  # anchors under unused keys only
    else:
        prefix, snippet = "", data.draw({"deep": DEEP, "string": HUGE_STRINGS, "number": HUGE_NUMBERS}[kind],
                                        label="value")
    if snippet is not None:
        where = data.draw(st.sampled_from(places + [("extra",)]), label="field")
        if where == ("extra",):
            tree["extra"] = None
        _put(tree, where, SLOT)
    path = FOLDER / "hostile.yaml"
    path.write_text(prefix + yaml.safe_dump(tree, allow_unicode=True, width=10 ** 9).replace(SLOT, snippet or SLOT))

    def run():
        try:
            _episode(path)
        except ConfigError as exc:
            assert str(exc).startswith(f"{path}: "), exc
            event("refused")
            return
        event("played")

    _within_2s_and_500mb(run)


API_SIGHT = st.one_of(COUNTS, st.floats(), st.lists(COUNTS, min_size=1, max_size=4),
                      st.lists(st.lists(st.integers(-2, 40), min_size=1, max_size=4), min_size=1, max_size=3))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)
@given(name=st.sampled_from(["3m", "dt-sz", "lbf-8x8-2p-2f-coop", "rware-tiny-2ag"]),
       n_envs=st.one_of(st.integers(1, 4), st.integers(1025, 2 ** 80), st.sampled_from([0, -1, 2 ** 63])),
       sight=st.one_of(st.none(), API_SIGHT), agent_sight=st.one_of(st.none(), API_SIGHT),
       actions=st.one_of(st.none(), st.lists(COUNTS, min_size=1, max_size=6)))
def test_hostile_api_calls_fail_clearly_or_play_within_2s_and_500mb(name, n_envs, sight, agent_sight, actions):
    """Huge counts through the API: n_envs, sight ranges (shared and per agent), actions; each call
    either plays or raises a ValueError that says what is wrong."""
    def run():
        try:
            env = smaclite_dsr.make_vec_env(name, n_envs, sight_range=sight, seed=0)
            env.reset()
            if agent_sight is not None:
                env.set_agent_sight_ranges(agent_sight)
            if actions is not None:
                env.step([actions] * env.n_envs)
            _episode(name, min(n_envs, 2), sight_range=sight)
        except ValueError as exc:
            message = str(exc)
            assert message and len(message) < 500 and "\n" not in message, message
            event(type(exc).__name__)
            return
        event("played")

    _within_2s_and_500mb(run)
