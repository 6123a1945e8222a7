"""Scenario files: every shipped map loads with SMAC's sizes; bad files are rejected clearly."""
import textwrap

import numpy as np
import pytest

import smaclite_dsr
from smaclite_dsr.scenario import known_scenarios, load_scenario
from smaclite_dsr.validate import ConfigError

SMAC = {  # map: (n_agents, n_enemies, n_actions, obs, global state, episode limit)
    "3m": (3, 3, 9, 30, 48, 60),
    "5m_vs_6m": (5, 6, 12, 55, 98, 70),
    "8m_vs_9m": (8, 9, 15, 85, 179, 120),
    "10m_vs_11m": (10, 11, 17, 105, 243, 150),
    "3s_vs_5z": (3, 5, 11, 48, 68, 250),
    "3s5z": (8, 8, 14, 128, 216, 150),
    "MMM2": (10, 12, 18, 176, 322, 180),
}


@pytest.mark.parametrize("name", sorted(SMAC))
def test_smac_sizes(name):
    n_agents, n_enemies, n_actions, obs, state, limit = SMAC[name]
    env = smaclite_dsr.make_env(name, state="global")
    info = env.get_env_info()
    assert (info["n_agents"], info["n_enemies"], info["n_actions"]) == (n_agents, n_enemies, n_actions)
    assert (info["obs_shape"], info["state_shape"], info["episode_limit"]) == (obs, state, limit)
    obs0, state0 = env.reset(seed=0)
    assert obs0.shape == (n_agents, obs) and obs0.dtype == np.float32 and state0.shape == (state,)
    assert env.get_avail_actions().shape == (n_agents, n_actions)
    assert len(info["obs_feature_names"]) == obs
    concat = smaclite_dsr.make_env(name)  # the paper's default state: all observations concatenated
    assert concat.get_env_info()["state_shape"] == n_agents * obs


@pytest.mark.parametrize("d", [3, 6, 9, 12, 15, 18, 21])
def test_obs_size_never_depends_on_sight(d):
    env = smaclite_dsr.make_env("3s5z", sight_range=d)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (8, 128)


def test_known_scenarios_listed():
    assert set(SMAC) <= set(known_scenarios())
    assert "units" not in known_scenarios()


def test_unknown_scenario_lists_known():
    with pytest.raises(ConfigError, match="unknown scenario 'nope'.*5m_vs_6m.*MMM2"):
        load_scenario("nope")


def write(tmp_path, text, name="map.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


GOOD = textwrap.dedent("""\
    name: duel
    episode_limit: 30
    map: {size: [20, 20]}
    allies: [{at: [5, 10], units: {marine: 2}}]
    enemies: [{at: [15, 10], units: {zealot: 1}}]
    attack_point: [5, 10]
    units:
      marine: {hp: 60}
      ghost: {hp: 100, damage: 10, cooldown: 1.07, range: 6, speed: 3.94, radius: 0.375,
              attributes: [biological, psionic]}
""")


def test_custom_file_by_path_with_unit_overrides(tmp_path):
    path = write(tmp_path, GOOD)
    scen = load_scenario(path)
    assert scen.name == "duel" and scen.n_agents == 2 and scen.units["marine"].hp == 60
    assert scen.units["ghost"].attacks == 1 and scen.units["zealot"].attacks == 2
    env = smaclite_dsr.make_env(str(path), seed=0)
    env.reset()
    assert env.vec.world.hp[0, 0] == 60
    assert env.get_env_info()["n_actions"] == 7


def test_overrides_in_make_env():
    env = smaclite_dsr.make_env("5m_vs_6m", episode_limit=5, spawn_jitter=0.0)
    assert env.episode_limit == 5
    assert env.vec.scenario.spawn_jitter == 0.0


@pytest.mark.parametrize("edit, match", [
    (("units: {marine: 2}", "units: {marin: 2}"), r"field 'allies\[0\]\.units\.marin': expected a known unit type"),
    (("episode_limit: 30\n", ""), r"field 'episode_limit': missing required field"),
    (("episode_limit: 30", "episode_limit: thirty"), r"field 'episode_limit': expected an integer, got 'thirty'"),
    (("units: {marine: 2}", "units: {marine: 0}"), r"field 'allies\[0\]\.units\.marine': expected a positive integer"),
    (("at: [5, 10], units: {marine: 2}", "at: [1, 10], units: {marine: 9}"),
     r"field 'allies\[0\]\.units': expected a group that fits"),
    (("attack_point: [5, 10]", "attack_point: [5]"), r"field 'attack_point': expected a list of 2 numbers"),
    (("attack_point: [5, 10]", "attack_point: [5, 10]\nspeed: 3"), r"field 'speed': unknown field"),
    (("marine: {hp: 60}", "marine: {hp: -1}"), r"field 'units\.marine\.hp': expected a positive number"),
    (("attributes: [biological, psionic]", "attributes: [biological, spooky]"), r"field 'units\.ghost\.attributes'"),
])
def test_bad_files_rejected_with_file_and_field(tmp_path, edit, match):
    path = write(tmp_path, GOOD.replace(*edit))
    with pytest.raises(ConfigError, match=match) as err:
        load_scenario(path)
    assert str(path) in str(err.value)


def test_malformed_yaml_names_the_file(tmp_path):
    path = write(tmp_path, "name: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML") as err:
        load_scenario(path)
    assert str(path) in str(err.value)


def test_missing_new_unit_stat(tmp_path):
    path = write(tmp_path, GOOD.replace("damage: 10, ", ""))
    with pytest.raises(ConfigError, match=r"field 'units\.ghost\.damage': missing required field"):
        load_scenario(path)
