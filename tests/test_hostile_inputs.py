"""The hostile inputs of issue 37's kind: counts that would crash or hang, names that would leave their folder
or outgrow the OS's limits, values taken silently, and YAML whose errors named no field. Each is refused in
one line naming the argument or field, the value and what is allowed, before anything is written (the
command-line cases run in-process here; `benchmarks/fuzz_scenarios.py` also runs them as processes, timed)."""
from __future__ import annotations

import dataclasses
import os
import re
import threading
import time
from pathlib import Path

import gymnasium
import numpy as np
import pytest

import smaclite_dsr
from smaclite_dsr.cli import main
from smaclite_dsr.envs.factory import parallel_env
from smaclite_dsr.scenario import load_scenario
from smaclite_dsr.sight.swucb import SlidingWindowUCB
from smaclite_dsr.train.config import available_memory
from smaclite_dsr.validate import ConfigError, load_yaml, parse_yaml

ROOT = Path(__file__).resolve().parents[1]
SEEDS_FILE = "name: many\nseeds: 1000000000\ngroups:\n  - scenarios: [3m]\n    trainers: [qmix]\n"

CASES = [  # argv ({t}: the folder that must stay unwritten, {f}: a folder of fixtures), the error line holds
    ("3m qmix --threads 100000 --out {t}", "argument --threads: expected a number of threads in 1..4,096"),
    ("3m qmix --threads 3000 --out {t}", "command line: field 'torch_threads': expected an integer in 1.."),
    ("3m qmix --t-max " + "1" + "0" * 30 + " --out {t}",
     "argument --t-max: expected a positive integer in 1..1,000,000,000,000, got a number of 31 digits"),
    ("3m qmix --dsr 1:100000000 --out {t}", "a sight-range set holds at most 1,024 ranges; 1:100000000 has "
                                            "100,000,000"),
    ("3m qmix --schedule 1:1000000:0.0001 --out {t}", "1:1000000:0.0001 has 9,999,990,001"),
    ("3m qmix --dsr 1:1e300 --out {t}", "1:1e300 has more than 10^18"),
    ("3m qmix --dsr 2,,4 --out {t}", "--dsr: expected positive distinct numbers separated by commas"),
    ("3m qmix --dsr 1:1024 --out {t}", "a name of 4,015 bytes, over the usual filesystem limit of 255 (NAME_MAX) "
                                            "(named for the sight setting: give "),
    ("3m qmix --variant " + "v" * 5000 + " --out {t}", "--variant 'vvvvvvvvvv"),
    ("3m qmix --variant ../../../escape --out {t}", "--variant '../../../escape': a name with '/'"),
    ("3m qmix --variant a/b --out {t}", "--variant 'a/b': a name with '/'"),
    ("3m qmix --variant .. --out {t}", "--variant '..': a name starting with '.'"),
    ("3m qmix --variant .hidden --out {t}", "--variant '.hidden': a name starting with '.'"),
    ("3m qmix --set buffer_size=1000000000000 --out {t}",
     "--set buffer_size: field 'buffer_size': 1,000,000,000,000 episodes would take over"),
    ("3m qmix --out {f}/afile/runs", "argument --out: {f}/afile/runs: {f}/afile is a file, not a folder"),
    ("replay 3m --out {f}/afile/x.gif", "argument --out: {f}/afile/x.gif: {f}/afile is a file, not a folder"),
    ("replay 3m --out {f}/dir.gif", "argument --out: {f}/dir.gif: a folder, not a file"),
    ("sweep {f}/seeds.yaml --list --out {t}", "field 'seeds': expected a number of seeds in 1..10,000"),
    ("sweep experiments/cpu-dilemma.yaml --seeds 1000000000 --list --out {t}",
     "argument --seeds: expected a number of seeds in 1..10,000"),
    ("sweep experiments/cpu-dilemma.yaml --workers -1 --out {t}", "argument --workers: expected a number of processes"),
    ("compare 3m --methods qmix --seeds 1000000000 --t-max 100 --out {t}", "--seeds: expected a number of seeds"),
    ("compare 3m --methods qmix --t-max 100 --workers 0 --out {t}", "--workers: expected a number of processes"),
    ("/dev/zero qmix --out {t}", "/dev/zero: a character device, not a scenario file"),
    ("{f}/fifo.yaml qmix --out {t}", "{f}/fifo.yaml: a FIFO (named pipe), not a scenario file"),
    ("{f} qmix --out {t}", "{f}: a folder, not a scenario file"),
    ("3m {f}/fifo.yaml --out {t}", "{f}/fifo.yaml: a FIFO (named pipe), not a trainer file"),
]


@pytest.fixture
def fixtures(tmp_path):
    f = tmp_path / "f"
    f.mkdir()
    (f / "afile").write_text("a file\n")
    (f / "dir.gif").mkdir()
    (f / "seeds.yaml").write_text(SEEDS_FILE)
    os.mkfifo(f / "fifo.yaml")
    return f


@pytest.mark.parametrize("argv, needle", CASES, ids=[c[0][:50].replace(" --out {t}", "") for c in CASES])
def test_a_hostile_command_line_is_one_error_line_in_under_2_s(tmp_path, fixtures, capsys, monkeypatch, argv, needle):
    monkeypatch.chdir(ROOT)
    t = tmp_path / "t"
    args = [a.format(t=t, f=fixtures) for a in argv.split(" ")]
    start = time.perf_counter()
    assert main(args) == 2
    assert time.perf_counter() - start < 2.0
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("smaclite-train") and needle.format(f=fixtures) in lines[0], lines
    assert not t.exists()


def test_an_empty_or_nul_variant_is_refused(tmp_path, capsys):
    for variant, needle in (("", "an empty name"), ("a\0b", "the control character '\\x00'")):
        assert main(["3m", "qmix", "--variant", variant, "--out", str(tmp_path / "t")]) == 2
        assert needle in capsys.readouterr().err
    assert not (tmp_path / "t").exists()


def test_a_buffer_too_large_for_memory_is_refused_where_it_is_made_and_leaves_no_folder(tmp_path, capsys):
    # 3m holds at least 60 steps x 3 agents x 9 bytes an episode (what the command line checks), in fact
    # about 25 KiB: half the episodes of that floor pass it and are refused where the buffer is made
    floor = 60 * 3 * 9
    size = available_memory() // floor // 2
    out = tmp_path / "runs"
    assert main(["3m", "qmix", "--t-max", "100", "--no-progress", "--out", str(out),
                 "--set", f"buffer_size={size}"]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith(f"smaclite-train: error: buffer_size {size:,}: the replay buffer would take ") and \
        "of memory available; at most" in err, err
    assert not out.exists()  # the folders the start made (the lock's, under OUT) are gone with it
    (out / "3m").mkdir(parents=True)  # a folder that was there before stays
    assert main(["3m", "qmix", "--t-max", "100", "--no-progress", "--out", str(out),
                 "--set", f"buffer_size={size}"]) == 2
    assert [p.name for p in out.rglob("*")] == ["3m"]


def test_test_generalisation_on_a_fixed_map_is_refused_before_anything_is_made(tmp_path, capsys):
    out = tmp_path / "runs"
    out.mkdir()
    start = time.perf_counter()
    assert main(["lbf-8x8-2p-2f-coop", "qmix", "--t-max", "100", "--no-progress", "--out", str(out),
                 "--set", "test_generalisation=true"]) == 2
    assert time.perf_counter() - start < 2.0
    assert "lbf-8x8-2p-2f-coop is a lbf map; only dynamic-team maps have test_sizes" in capsys.readouterr().err
    assert list(out.iterdir()) == []  # OUT was there before: it stays, empty, and nothing under it


# ----- the env APIs ------------------------------------------------------------------------------------
@pytest.mark.parametrize("actions, shown", [((1.5, 1, 1), "1.5 (float)"), ((True, 1, 1), "True (bool)"),
                                            ((1, np.float32(2), 1), "(float32)"), ((1, 1, "1"), "'1' (str)")])
def test_gymnasium_actions_are_integers(actions, shown):
    env = gymnasium.make("smaclite_dsr/3m-v0")
    env.reset(seed=0)
    agent = next(i for i, a in enumerate(actions) if type(a) is not int)
    expected = rf"agent {agent}: expected an integer action in 0..8, got .*{re.escape(shown)}"
    with pytest.raises(ValueError, match=expected):
        env.step(actions)
    env.step((1, 1, 1))
    env.step(np.array([1, 1, 1]))


@pytest.mark.parametrize("kwargs, name", [({"autoreset": "no"}, "autoreset"), ({"autoreset": 1}, "autoreset"),
                                          ({"attack_requires_sight": "no"}, "attack_requires_sight")])
def test_flags_are_booleans(kwargs, name):
    with pytest.raises(ValueError, match=f"{name} must be True or False, got"):
        smaclite_dsr.make_vec_env("3m", 1, **kwargs)
    smaclite_dsr.make_vec_env("3m", 1, attack_requires_sight=np.bool_(True), autoreset=False).close()


def test_closed_envs_refuse_sight_ranges_and_render():
    vec = smaclite_dsr.make_vec_env("3m", 2)
    vec.close()
    for call in (lambda: vec.set_sight_range(3), lambda: vec.set_agent_sight_ranges([3, 3, 3])):
        with pytest.raises(RuntimeError, match="3m: this env is closed"):
            call()
    gym_env = gymnasium.make("smaclite_dsr/3m-v0", render_mode="rgb_array")
    gym_env.reset(seed=0)
    gym_env.close()
    pz = parallel_env("3m", render_mode="rgb_array")
    pz.reset(seed=0)
    pz.close()
    for call in (gym_env.unwrapped.render, pz.render, lambda: gym_env.unwrapped.set_sight_range(3)):
        with pytest.raises(RuntimeError, match="3m: this env is closed"):
            call()


def test_reset_options_and_agent_indices_are_checked():
    pz = parallel_env("3m")
    gym_env = gymnasium.make("smaclite_dsr/3m-v0").unwrapped
    for reset in (pz.reset, gym_env.reset):
        with pytest.raises(ValueError, match=r"options must be None or a dict .*got 'x' \(str\)"):
            reset(options="x")
        reset(options={"sight_range": 3})
    with pytest.raises(ValueError, match=r"unknown reset option\(s\) \['d'\]"):
        gym_env.reset(options={"d": 3})
    with pytest.warns(UserWarning, match=r"reset: unknown option\(s\) \['d'\] ignored"):
        pz.reset(options={"d": 3})  # PettingZoo's own API test resets with options of its own: not silently
    env = smaclite_dsr.make_env("3m", seed=0)
    env.reset()
    for bad in (5, 3, -1, True, 1.0):
        for call in (env.get_obs_agent, env.get_avail_agent_actions):
            with pytest.raises(ValueError, match=rf"agent_id must be an integer in 0..2, got {bad!r}"):
                call(bad)
    assert np.array_equal(env.get_obs_agent(2), env.get_obs()[2])


# ----- YAML --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("line, message", [
    ("sight_range: !!map [1, 2]", r"field 'sight_range' \(line 18\): expected a mapping \(\{key: value, ...\}\), "
                                  r"got a sequence"),
    ("sight_range: !!bool maybe", r"field 'sight_range' \(line 18\): expected !!bool: true or false, got 'maybe'"),
    ("sight_range: !!int nine", r"field 'sight_range' \(line 18\): expected !!int: an integer"),
    ("sight_range: !!float x", r"field 'sight_range' \(line 18\): expected !!float: a number, got 'x'"),
    ("sight_range: 2001-13-45", r"field 'sight_range' \(line 18\): expected !!timestamp: a date"),
    ("sight_range: !!seq {a: 1}", r"field 'sight_range' \(line 18\): expected !!seq: a sequence"),
    ("sight_range: !!python/object:os.system {}", r"field 'sight_range' \(line 18\): unknown tag "
                                                  r"!!python/object:os.system"),
    ("sight_range: {<<: 5}", r"field 'sight_range.<<' \(line 18\): expected a mapping or a list of mappings to merge"),
])
def test_a_value_yaml_cannot_build_names_the_file_field_and_line(tmp_path, line, message):
    text = (ROOT / "scenarios" / "3m.yaml").read_text().replace("sight_range: 9", line)
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=f"^{path}: {message}"):
        load_scenario(path)


def test_the_merge_key_works_as_yaml_1_1_says(tmp_path):
    text = (ROOT / "scenarios" / "3m.yaml").read_text().replace(
        "allies:\n  - at: [9, 16]\n    units: {marine: 3}\nenemies:\n  - at: [23, 16]\n    units: {marine: 3}\n",
        "allies:\n  - &side {at: [9, 16], units: {marine: 3}}\nenemies:\n  - <<: *side\n    at: [23, 16]\n")
    assert "<<" in text
    path = tmp_path / "3m.yaml"
    path.write_text(text)
    assert dataclasses.replace(load_scenario(path), source="") == dataclasses.replace(load_scenario("3m"), source="")
    assert parse_yaml("a: &a {x: 1, y: 2}\nb: &b {z: 3}\nc:\n  <<: [*a, *b]\n  y: 5\n")["c"] == {"x": 1, "y": 5, "z": 3}
    with pytest.raises(ConfigError, match=r"merge key '<<' given twice in one mapping, on line 4 \(first on line 3\)"):
        parse_yaml("a: &a {x: 1}\nc:\n  <<: *a\n  <<: *a\n")
    with pytest.raises(ConfigError, match=r"duplicate key 'x' on line 4 \(first given on line 3\)"):
        parse_yaml("a: &a {x: 1}\nc:\n  x: 2\n  x: 3\n  <<: *a\n")


def test_a_fifo_folder_or_device_is_named_for_what_it_is_and_never_read(tmp_path):
    fifo = tmp_path / "exp.yaml"
    os.mkfifo(fifo)
    found: list = []
    reader = threading.Thread(target=lambda: found.append(_error(lambda: load_yaml(fifo))), daemon=True)
    reader.start()
    reader.join(timeout=5)
    if reader.is_alive():  # unblock the reader before failing
        with open(fifo, "w"):
            pass
        pytest.fail("reading a FIFO blocked")
    assert found == [f"{fifo}: a FIFO (named pipe), not a YAML file"]
    assert _error(lambda: load_yaml("/dev/zero")) == "/dev/zero: a character device, not a YAML file"
    assert _error(lambda: load_yaml(tmp_path)) == f"{tmp_path}: a folder, not a YAML file"
    assert _error(lambda: load_scenario(tmp_path)) == f"{tmp_path}: a folder, not a scenario file (a YAML file)"


def _error(call) -> str:
    try:
        call()
    except ConfigError as exc:
        return str(exc)
    return "no error"


def test_a_return_scale_that_would_overflow_is_refused_and_a_controller_takes_only_finite_returns(tmp_path):
    path = tmp_path / "tiny.yaml"
    path.write_text((ROOT / "scenarios" / "3m.yaml").read_text().replace("return_scale: 20", "return_scale: 1.0e-308"))
    with pytest.raises(ConfigError, match=r"field 'return_scale': expected a number >= 1e-06, got 1e-308"):
        load_scenario(path)
    controller = SlidingWindowUCB((3.0, 6.0, 9.0))
    for bad in (float("inf"), float("nan")):
        with pytest.raises(ValueError, match="not a finite number"):
            controller.update(3.0, bad)
    controller.update(3.0, 1.0)
    assert controller.stats()[3.0] == (1.0, 1)  # the refused returns left nothing behind


def test_a_two_dimensional_env_ids_is_refused():
    env = smaclite_dsr.make_vec_env("3m", 2, seed=0)
    env.reset()
    with pytest.raises(ValueError, match=r"env_ids must be a flat list of env indices, got an array of shape \(1, 2\)"):
        env.reset_envs([[0, 1]])
    env.close()
