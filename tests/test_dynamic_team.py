"""Dynamic-team maps (REFIL's SMAC-DT) and the entity view of combat maps."""
import numpy as np
import pytest

import smaclite_dsr
from smaclite_dsr.envs.policies import POLICIES, play_episodes
from smaclite_dsr.scenario import load_scenario
from smaclite_dsr.validate import ConfigError


def test_compositions_and_sampling_frequencies():
    scen = load_scenario("dt-sz")
    comps = scen.compositions("train")
    assert len(comps) == 4 + 5 + 6  # multisets of {stalker, zealot} of size 3, 4, 5
    env = smaclite_dsr.make_vec_env("dt-sz", 50, seed=0)
    sizes, same = [], []
    for k in range(40):
        env.reset(seed=k)
        present = env.world.alive
        types = env.world.type_id
        for e in range(env.n_envs):
            a = sorted(types[e, :5][present[e, :5]].tolist())
            b = sorted(types[e, 5:][present[e, 5:]].tolist())
            same.append(a == b)
            sizes.append(len(a))
    assert all(same)  # both sides get the same composition
    freq = np.bincount(sizes, minlength=6)[3:] / len(sizes)
    np.testing.assert_allclose(freq, [4 / 15, 5 / 15, 6 / 15], atol=0.03)  # uniform over compositions


def test_medivacs_and_colossi_optional():
    mmm = load_scenario("dt-MMM").compositions()
    assert any("medivac" not in c for c in mmm) and any(c.count("medivac") == 2 for c in mmm)
    assert all(3 <= len(c) <= 5 and any(u != "medivac" for u in c) for c in mmm)
    csz = load_scenario("dt-csz").compositions()
    assert max(c.count("colossus") for c in csz) == 2


def test_padded_teams_masks():
    env = smaclite_dsr.make_vec_env("dt-sz", 64, seed=1)
    env.reset()
    ent_mask = env.get_entity_mask()
    avail = env.get_avail_actions()
    obs_mask = env.get_obs_mask()
    assert ent_mask.shape == (64, 10) and ent_mask.any()  # some episodes have fewer than 5 a side
    for e in range(64):
        absent_agents = np.flatnonzero(ent_mask[e, :5])
        for a in absent_agents:
            assert avail[e, a].tolist() == [1] + [0] * 10  # padded agents can only take the no-op
            assert obs_mask[e, a].all()  # and see nothing
        for a in np.flatnonzero(ent_mask[e, :5] == 0):
            assert obs_mask[e, a, a] == 0  # an agent always sees itself
            assert obs_mask[e, a, ent_mask[e] == 1].all()  # never padded slots
    assert not env.get_obs()[ent_mask[:, :5] == 1].any()  # their flat observations are zero


def hand_placed():
    env = smaclite_dsr.make_env("3s5z", seed=0, spawn_jitter=0.0)
    env.reset()
    w = env.vec.world
    w.pos[0, :] = [100, 100]  # park everyone far away ...
    w.alive[0, 1:8] = False
    w.alive[0, 9:] = False
    w.pos[0, 0] = (10, 16)  # ... then: ally stalker 0 at (10, 16), enemy stalker (entity 8) 5 east of it
    w.pos[0, 8] = (15, 16)
    w.hp[0, 8] = 40
    w.shield[0, 8] = 20
    env.vec._invalidate()
    return env


def test_entity_features_on_hand_placed_units():
    env = hand_placed()
    vec = env.vec
    names = vec.entity_layout.names()
    ent = vec.get_entities()[0]
    assert ent.shape == (16, len(names))
    enemy = dict(zip(names, ent[8]))
    assert enemy["tag_8"] == 1 and sum(v for k, v in enemy.items() if k.startswith("tag_")) == 1
    assert enemy["type_stalker"] == 1 and enemy["type_zealot"] == 0
    assert enemy["health"] == pytest.approx(40 / 80) and enemy["shield"] == pytest.approx(20 / 80)
    assert enemy["map_x"] == pytest.approx((15 - 16) / 32) and enemy["map_y"] == pytest.approx(0)
    assert enemy["com_x"] == pytest.approx((15 - 12.5) / 32)  # centre of mass of the two live units: 12.5
    assert all(v == 0 for k, v in enemy.items() if k.startswith("avail_"))  # enemies carry no action bits
    me = dict(zip(names, ent[0]))
    assert me["avail_6"] == 1  # its attack on enemy 0 (tagged 8) is available: within 6
    dead = dict(zip(names, ent[3]))
    assert dead["tag_3"] == 1 and dead["type_zealot"] == 1 and dead["health"] == 0 and dead["map_x"] == 0


def test_sight_changes_only_the_mask():
    env = hand_placed()
    vec = env.vec
    ent9, mask9 = vec.get_entities().copy(), vec.get_obs_mask().copy()
    assert mask9[0, 0, 8] == 0  # 5 away, seen with d = 9
    env.set_sight_range(4)
    np.testing.assert_array_equal(vec.get_entities(), ent9)
    assert vec.get_obs_mask()[0, 0, 8] == 1  # hidden with d = 4
    assert vec.get_obs_mask()[0, 0, 0] == 0
    assert vec.get_obs_mask()[0, 0, 3] == 1  # dead units are hidden


def test_train_and_test_team_sizes():
    env = smaclite_dsr.make_vec_env("dt-sz", 4, seed=0, test_sizes=[6, 7, 8], split="test")
    assert env.n_agents == 8 and env.get_env_info()["n_entities"] == 16
    env.reset()
    sizes = (~env.get_entity_mask()[:, :8].astype(bool)).sum(axis=1)
    assert (sizes >= 6).all()
    train = smaclite_dsr.make_vec_env("dt-sz", 4, seed=0, test_sizes=[6, 7, 8])
    train.reset()
    assert ((~train.get_entity_mask()[:, :8].astype(bool)).sum(axis=1) <= 5).all()  # padded to 8, trains on 3-5


def test_dynamic_episodes_run_and_reproduce():
    def run(seed):
        env = smaclite_dsr.make_vec_env("dt-MMM", 4, seed=seed)
        env.reset()
        rng = np.random.default_rng(0)
        rets = []
        for _ in range(200):
            av = env.get_avail_actions()
            _, d, infos = env.step((rng.random(av.shape) * av).argmax(-1))
            rets += [infos[e]["episode"]["return"] for e in np.flatnonzero(d)]
        return rets
    a = run(3)
    assert len(a) > 4 and a == run(3)
    assert max(a) <= 20 + 1e-4


def test_bad_dynamic_file(tmp_path):
    p = tmp_path / "dt.yaml"
    p.write_text("name: x\nkind: dynamic_team\nepisode_limit: 10\nmap: {size: [32, 32]}\n"
                 "groups: [{types: [stalker], size: [3, 4]}]\ntrain_sizes: [7]\ntest_sizes: [3]\n"
                 "unit_types: [stalker]\n")
    with pytest.raises(ConfigError, match=r"field 'train_sizes': expected team sizes that the groups can make"):
        load_scenario(p)


def test_enemy_handicap_takes_units_from_the_scripted_side_only():
    env = smaclite_dsr.make_vec_env("dt-MMM", 64, seed=2, enemy_handicap=2)
    sym = smaclite_dsr.make_vec_env("dt-MMM", 64, seed=2)
    env.reset()
    sym.reset()
    w, A = env.world, env.n_agents
    allies, enemies = w.alive[:, :A].sum(axis=1), w.alive[:, A:].sum(axis=1)
    assert (enemies == allies - 2).all()
    # the allies are the symmetric env's: the handicap draws after the composition and the spawn
    np.testing.assert_array_equal(w.alive[:, :A], sym.world.alive[:, :A])
    np.testing.assert_array_equal(w.type_id[:, :A], sym.world.type_id[:, :A])
    # every enemy side keeps a unit that can attack (a team of marauder + 2 medivacs keeps the marauder)
    healer = env.table.healer[w.type_id[:, A:]]
    assert ((w.alive[:, A:] & ~healer).sum(axis=1) >= 1).all()
    # the units taken out count as dead: the scripted heuristic that wins few symmetric battles wins most here
    assert _focus_fire_win_rate(env) > 0.6 > _focus_fire_win_rate(sym) + 0.2


def _focus_fire_win_rate(env) -> float:
    return float(np.mean([ep["battle_won"] for ep in play_episodes(env, POLICIES["focus_fire"](), env.n_envs)]))


def test_enemy_handicap_must_leave_the_smallest_team_a_unit():
    with pytest.raises(ConfigError, match=r"field 'enemy_handicap': expected fewer units than the smallest team \(3\)"):
        load_scenario("dt-sz", enemy_handicap=3)
    with pytest.raises(ConfigError, match=r"field 'enemy_handicap': expected an integer >= 0"):
        load_scenario("dt-sz", enemy_handicap=-1)
