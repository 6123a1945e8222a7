"""The scripted policies on hand-built unit states, and the map fingerprint on a few episodes."""
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import smaclite_dsr
from smaclite_dsr.envs.combat.unit_view import UnitView
from smaclite_dsr.envs.policies import NOOP, STOP, AttackNearest, FocusFire, Kite, StopPolicy

spec = importlib.util.spec_from_file_location(
    "map_fingerprint", Path(__file__).resolve().parent.parent / "benchmarks" / "map_fingerprint.py")
map_fingerprint = importlib.util.module_from_spec(spec)
sys.modules[spec.name] = map_fingerprint  # dataclasses look their module up
spec.loader.exec_module(map_fingerprint)

MARINE_REACH = 5 + 2 * 0.375


def view(agents, enemies, cooldown=None, healer=None, avail_moves=(1, 1, 1, 1), n_actions=None):
    """One env of marines: `agents` and `enemies` are lists of (x, y, hp); the masks follow SMAC's rules
    (targets alive within 6 of the agent's centre, moves as given)."""
    units = agents + enemies
    A, U = len(agents), len(units)
    n_actions = n_actions or 6 + len(enemies)
    pos = np.array([[u[:2] for u in units]], dtype=float)
    hp = np.array([[u[2] for u in units]], dtype=float)
    alive = hp > 0
    healer = np.zeros((1, U), bool) if healer is None else np.array([healer + [False] * len(enemies)])
    avail = np.zeros((1, A, n_actions), np.int8)
    for a in range(A):
        if not alive[0, a]:
            avail[0, a, NOOP] = 1
            continue
        avail[0, a, STOP] = 1
        avail[0, a, 2:6] = avail_moves
        for j in range(len(enemies)):
            if healer[0, a]:
                ok = j < A and alive[0, j] and j != a and not healer[0, j]
            else:
                ok = alive[0, A + j] and np.linalg.norm(pos[0, A + j] - pos[0, a]) <= 6
            avail[0, a, 6 + j] = ok
    return UnitView(n_agents=A, pos=pos, alive=alive, hp=hp, shield=np.zeros((1, U)), max_hp=np.full((1, U), 45.0),
                    max_shield=np.zeros((1, U)),
                    cooldown=np.zeros((1, U)) if cooldown is None else np.array([cooldown + [0] * len(enemies)], float),
                    attack_range=np.full((1, U), 5.0), radius=np.full((1, U), 0.375), healer=healer, avail=avail)


def test_focus_fire_picks_the_weakest_enemy_in_reach_and_attack_nearest_the_nearest():
    # enemy 0 near and healthy, enemy 1 in reach and weak, enemy 2 weakest but beyond reach (5.9 > 5.75)
    v = view([(10, 16, 45)], [(13, 16, 45), (15, 16, 10), (10, 21.9, 5)])
    assert FocusFire().act(v).tolist() == [[6 + 1]]
    assert AttackNearest().act(v).tolist() == [[6 + 0]]
    # nobody in reach: focus fire attacks (walks to) the nearest target instead
    v = view([(10, 16, 45)], [(15.9, 16, 45), (10, 21.95, 5)])
    assert FocusFire().act(v).tolist() == [[6 + 0]]


def test_all_agents_focus_the_same_enemy():
    v = view([(10, 16, 45), (10, 17, 45), (10, 15, 45)], [(14, 16, 30), (14, 17, 20), (14, 15, 20)])
    assert FocusFire().act(v).tolist() == [[7, 7, 7]]  # the weakest, ties to the lowest id


def test_no_target_walks_toward_the_nearest_enemy_and_the_dead_take_the_no_op():
    v = view([(10, 16, 45), (10, 10, 0)], [(20, 17, 45), (10, 30, 45)])
    acts = FocusFire().act(v)
    assert acts.tolist() == [[4, NOOP]]  # east: the larger offset to enemy 0 (dx 10, dy 1)
    assert AttackNearest().act(v).tolist() == [[4, NOOP]]
    blocked = view([(10, 16, 45)], [(20, 17, 45)], avail_moves=(1, 1, 0, 1))
    assert FocusFire().act(blocked).tolist() == [[STOP]]


def test_healer_heals_the_most_damaged_ally():
    v = view([(10, 16, 45), (11, 16, 20), (12, 16, 30)], [(30, 16, 45)] * 3, healer=[True, False, False])
    assert FocusFire().act(v)[0, 0] == 6 + 1


def test_kite_shoots_when_ready_and_steps_away_on_cooldown():
    enemies = [(14, 16, 100), (14, 19, 50)]
    ready = view([(10, 16, 45)], enemies, cooldown=[0])
    assert Kite().act(ready).tolist() == FocusFire().act(ready).tolist() == [[7]]
    almost = view([(10, 16, 45)], enemies, cooldown=[7])  # fires within the 8 loops of the step
    assert Kite().act(almost).tolist() == [[7]]
    cooling = view([(10, 16, 45)], enemies, cooldown=[8])
    assert Kite().act(cooling).tolist() == [[5]]  # west, away from the nearest enemy
    cornered = view([(10, 16, 45)], enemies, cooldown=[8], avail_moves=(1, 1, 1, 0))
    assert Kite().act(cornered).tolist() == [[3]]  # west blocked: south ends farther from the nearer enemy


def test_policies_read_the_env_through_its_unit_view():
    env = smaclite_dsr.make_vec_env("3s5z", 3, seed=2)
    env.reset()
    v = env.unit_view()
    assert v.pos.shape == (3, 16, 2) and v.avail.shape == (3, 8, env.n_actions)
    np.testing.assert_array_equal(v.max_shield[0, :3], 80.0)  # stalkers first
    for policy in (FocusFire(), AttackNearest(), Kite()):
        np.testing.assert_array_equal(policy(env), policy.act(env.unit_view()))
        env.step(policy(env))  # every action chosen is available


def test_final_health_is_the_ended_episodes():
    env = smaclite_dsr.make_vec_env("3m", 2, seed=0)
    env.reset()
    while True:
        _, terminated, infos = env.step(StopPolicy()(env))
        if terminated.any():
            e = int(np.flatnonzero(terminated)[0])
            assert infos[e]["final_health"][:3].tolist() == [0.0, 0.0, 0.0]  # passive agents all die
            assert env.get_health()[e].tolist() == [45.0] * 6  # the new episode
            return


def test_fingerprint_counts_and_reproduces():
    row = map_fingerprint.fingerprint("3m", "stop", 4, seed=1)
    assert (row.episodes, row.wins, row.timeouts, row.dealt_per_agent, row.taken_per_agent) == (4, 0, 0, 0.0, 45.0)
    a, b = (map_fingerprint.fingerprint("dt-sz", "random", 3, seed=5) for _ in range(2))
    assert a.episodes == 3 and a.mean_return > 0
    assert (a.mean_return, a.mean_length, a.dealt_per_agent) == (b.mean_return, b.mean_length, b.dealt_per_agent)
    table = map_fingerprint.markdown([row])
    assert "| 3m | stop | 0.00 (0.00-0.49) | 0.00 |" in table


def test_wilson_interval():
    lo, hi = map_fingerprint.wilson(14, 100)
    assert (round(lo, 3), round(hi, 3)) == (0.085, 0.221)
    assert map_fingerprint.wilson(0, 200)[0] == 0.0 and map_fingerprint.wilson(200, 200)[1] == 1.0


def test_fingerprint_cli_rejects_bad_input(capsys):
    with pytest.raises(SystemExit):
        map_fingerprint.main(["--policies", "dance"])
    assert "--policies: unknown ['dance']" in capsys.readouterr().err
