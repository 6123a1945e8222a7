"""Combat rules on hand-built battles, against hand computations.

Time base: 22.4 game loops per Faster second, so cooldowns in loops are round(seconds x 22.4):
marine 0.61 s -> 14, stalker 1.34 s -> 30, zealot 0.86 s -> 19, marauder 1.07 s -> 24."""
import numpy as np
import pytest

from smaclite_dsr.sim.clock import LOOPS_PER_SECOND, SHIELD_REGEN_DELAY_LOOPS
from smaclite_dsr.sim.orders import Order


def test_cooldowns_in_loops(battle):
    b = battle([("marine", (10, 10))], [("marine", (14, 10))])
    t = b.table
    assert [t.cooldown_loops[t.index(n)] for n in ("marine", "stalker", "zealot", "marauder")] == [14, 30, 19, 24]


def test_marine_vs_marine_time_to_kill(battle):
    # 45 hp / 6 damage -> 8 hits, at loops 0, 14, ..., 98; both fire together and die together.
    b = battle([("marine", (10, 10))], [("marine", (14, 10))])
    b.attack(0, 1)
    expected = {1: 39, 2: 33, 3: 33, 4: 27, 5: 27, 6: 21, 7: 21, 8: 15, 9: 9, 10: 9, 11: 3, 12: 3}
    for step in range(1, 13):
        b.loops(8)
        assert b.hp(1) == pytest.approx(expected[step]), step
        assert b.hp(0) == pytest.approx(expected[step]), step  # the scripted marine shoots back
    b.loops(8)
    assert not b.world.alive[0].any()  # loop 98: simultaneous resolution, both die


def test_stalker_vs_zealot_shields_then_armor(battle):
    # stalker 13 per shot (its +5 is vs armored; zealots are light); zealot shield 50, armor 1
    b = battle([("stalker", (10, 10))], [("zealot", (16, 10))], overrides={"zealot": {"speed": 0.0}})
    b.attack(0, 1)
    seen = []
    for _ in range(5):
        b.loops(30)
        seen.append((b.shield(1), b.hp(1)))
    # hits at loops 0, 30, 60, 90, 120: shield 37, 24, 11; then 2 passes the shield -> 2 - 1 armor = 1
    assert seen[:4] == [(37, 100), (24, 100), (11, 100), (0, 99)]
    assert seen[4] == (0, 87)  # a full shot on hp: 13 - 1 armor


def test_zealot_attacks_twice_each_losing_armor(battle):
    # zealot 8 x 2 against a marauder (armor 1, no shields): 2 x (8 - 1) = 14 per volley
    b = battle([("zealot", (10, 10))], [("marauder", (11.1, 10))], overrides={"marauder": {"speed": 0.0}})
    b.attack(0, 1)
    b.loops(2)
    assert b.hp(1) == pytest.approx(125 - 14)
    b.loops(18)  # loop 19: second volley
    assert b.hp(1) == pytest.approx(125 - 28)


def test_marauder_bonus_vs_armored(battle):
    b = battle([("marauder", (10, 10)), ("marauder", (10, 20))],
               [("stalker", (15, 10)), ("marine", (15, 20))],
               overrides={"stalker": {"damage": 0.0}, "marine": {"damage": 0.0}})
    b.attack(0, 2)
    b.attack(1, 3)
    b.loops(2)
    assert b.shield(2) == pytest.approx(80 - 20)  # 10 + 10 vs armored, all on shields
    assert b.hp(3) == pytest.approx(45 - 10)  # marines are light: no bonus, no armor


def test_medivac_heal_rate_and_energy(battle):
    b = battle([("medivac", (10, 10)), ("marine", (11, 10))], [("marine", (60, 60))])
    b.world.hp[0, 1] = 20.0
    b.order(0, Order.HEAL, target=1)
    b.loops(8)
    heal = 12.6 / LOOPS_PER_SECOND  # 0.5625 hp per loop
    assert b.hp(1) == pytest.approx(20 + 8 * heal)
    regen = 0.5625 / 16  # energy per loop
    assert b.world.energy[0, 0] == pytest.approx(50 - 8 * heal / 3 + 8 * regen)


def test_medivac_needs_energy_to_start(battle):
    b = battle([("medivac", (10, 10)), ("marine", (11, 10))], [("marine", (60, 60))])
    b.world.hp[0, 1] = 20.0
    b.world.energy[0, 0] = 4.0
    b.order(0, Order.HEAL, target=1)
    b.loops(8)
    assert b.hp(1) == 20.0  # 4 energy < 5 needed to start


def test_shield_regeneration_delay(battle):
    b = battle([("stalker", (10, 10))], [("stalker", (40, 40))])
    b.world.shield[0, 0] = 40.0
    b.world.shield_delay[0, 0] = SHIELD_REGEN_DELAY_LOOPS  # just hit
    b.loops(160)
    assert b.shield(0) == 40.0  # 10 Normal seconds without regeneration
    b.loops(16)
    assert b.shield(0) == pytest.approx(42.0)  # then 2 per Normal second (16 loops)


def test_colossus_beam_hits_a_line_across_the_target(battle):
    b = battle([("colossus", (10, 10))],
               [("marine", (17, 10)), ("marine", (17, 11)), ("marine", (17, 13)), ("marine", (18.5, 10))],
               overrides={"marine": {"damage": 0.0, "speed": 0.0}})
    b.attack(0, 1)
    b.loops(2)
    volley = 2 * (10 + 5)  # 10 x 2, +5 vs light; marines have no armor
    assert b.hp(1) == pytest.approx(45 - volley)  # the target
    assert b.hp(2) == pytest.approx(45 - volley)  # 1 across: inside the 2.8-wide beam
    assert b.hp(3) == 45.0  # 3 across: outside
    assert b.hp(4) == 45.0  # behind the target along the line of fire: outside the 0.3 depth


def test_attack_order_walks_into_range_then_fires(battle):
    b = battle([("marine", (10, 10))], [("marine", (30, 10))], overrides={"marine": {"speed": 3.15}})
    b.world.team[0, 1] = 0  # make the target passive too: an uncontested walk
    b.attack(0, 1)
    b.loops(8)
    assert b.world.pos[0, 0, 0] == pytest.approx(10 + 3.15 * 8 / LOOPS_PER_SECOND, abs=1e-6)
    b.loops(120)
    reach = 5 + 2 * 0.375
    gap = b.world.pos[0, 1, 0] - b.world.pos[0, 0, 0]
    assert reach - 0.2 <= gap <= reach + 1e-6  # stopped at its range (edge to edge)
    assert b.hp(1) < 45


def test_air_units_pass_over_ground_units(battle):
    b = battle([("medivac", (10, 10)), ("marine", (14, 10.2))], [("marine", (60, 60))])
    b.order(0, Order.MOVE, goal=(18, 10))
    b.loops(64)
    assert b.world.pos[0, 0, 0] == pytest.approx(18, abs=0.06)  # flew straight over the marine
    assert b.world.pos[0, 1, 0] == pytest.approx(14)  # which was not pushed


def test_ground_units_collide(battle):
    b = battle([("marine", (10, 10)), ("marine", (14, 10))], [("marine", (60, 60))])
    b.order(0, Order.MOVE, goal=(18, 10))
    b.loops(64)
    d = np.linalg.norm(b.world.pos[0, 0] - b.world.pos[0, 1])
    assert d >= 0.75 * 0.95  # never through each other (at most 5% overlap)
    assert b.world.pos[0, 1, 0] > 14.1  # the one in the way was pushed


def test_walls_keep_units_inside(battle):
    b = battle([("marine", (2, 10))], [("marine", (60, 60))])
    b.order(0, Order.MOVE, goal=(-5, 10))
    b.loops(64)
    assert b.world.pos[0, 0, 0] == pytest.approx(0.375, abs=1e-6)


def test_scripted_enemy_attack_moves_and_engages(battle):
    b = battle([("marine", (10, 32))], [("marine", (40, 32))])
    b.world.attack_point[0] = (10, 32)
    b.loops(8)
    assert b.world.order[0, 1] == Order.ATTACK_MOVE and b.world.pos[0, 1, 0] < 40  # walking to the point
    for _ in range(40):
        b.loops(8)
        if b.world.order[0, 1] == Order.ATTACK:
            break
    assert b.world.order[0, 1] == Order.ATTACK and b.world.target[0, 1] == 0  # acquired the ally
    gap = np.linalg.norm(b.world.pos[0, 1] - b.world.pos[0, 0]) - 0.75
    assert gap <= 5.0 + 0.2  # within its scan range 5 (edge to edge) when it acquired
    b.loops(16)
    assert b.hp(0) < 45


def test_scripted_enemy_retaliates_against_attacker_out_of_scan_range(battle):
    # a stalker shooting from 6 (edge) is beyond a zealot's scan range 5: the zealot chases it
    b = battle([("stalker", (10, 10))], [("zealot", (17.1, 10))])
    b.world.attack_point[0] = (60, 60)
    b.attack(0, 1)
    b.loops(2)
    assert b.world.target[0, 1] == 0 and b.world.order[0, 1] == Order.ATTACK
    b.loops(8)
    assert b.world.pos[0, 1, 0] < 17.1  # moving toward the attacker


@pytest.mark.parametrize("kind,gap,acquired", [("marine", 5.3, True), ("marine", 5.7, False),
                                                ("stalker", 6.3, True), ("stalker", 6.7, False),
                                                ("zealot", 4.9, True), ("zealot", 5.2, False)])
def test_scripted_scan_range_is_the_weapon_range_plus_half_at_least_5(battle, kind, gap, acquired):
    # StarCraft II since Legacy of the Void: a marine (range 5) scans 5.5, a stalker (6) 6.5, a zealot
    # (melee) 5, edge to edge. An idle enemy at its attack point and an ally standing `gap` away.
    r = {"marine": 0.375, "stalker": 0.625, "zealot": 0.5}[kind]
    b = battle([("marine", (32.0 + gap + r + 0.375, 32.0))], [(kind, (32.0, 32.0))])
    b.loops(2)
    assert bool(b.world.order[0, 1] == Order.ATTACK and b.world.target[0, 1] == 0) == acquired


@pytest.mark.parametrize("search", [0.0, 9.0])
def test_an_idle_scripted_unit_waits_at_the_attack_point_unless_it_searches(battle, search):
    # the marine stands at its attack point; the ally 8 away (edge to edge: 9 - 2 x 0.375) is beyond
    # its scan range 5: SMAClite's enemy waits there for good, one that searches 9 walks to it and fires
    b = battle([("marine", (41.0, 32.0))], [("marine", (32.0, 32.0))])
    b.world.state.search_range[:] = search
    b.loops(8)
    assert b.world.order[0, 1] == Order.ATTACK_MOVE
    goal = (41.0, 32.0) if search else (32.0, 32.0)
    assert tuple(b.world.goal[0, 1]) == pytest.approx(goal)
    b.loops(8 * 3)
    if search:
        assert b.world.order[0, 1] == Order.ATTACK and b.world.target[0, 1] == 0  # in scan range: acquired
        b.loops(8 * 15)
        assert b.hp(0) == 0 and tuple(b.world.goal[0, 1]) == pytest.approx((32.0, 32.0))  # killed; back to the point
    else:
        b.loops(8 * 15)
        assert b.world.pos[0, 1] == pytest.approx((32.0, 32.0), abs=1e-6) and b.hp(0) == 45


def test_enemy_search_range_is_a_scenario_field_that_finds_agents_that_hide():
    from smaclite_dsr.envs import make_vec_env

    for search, expect_timeouts in ((0.0, True), (9.0, False)):
        env = make_vec_env("3m", 2, seed=0, enemy_search_range=search)
        env.reset(seed=0)
        lengths = []
        while len(lengths) < 2:  # the agents walk west, away from the enemies' attack point, and never fire
            avail = env.get_avail_actions()
            _, terminated, infos = env.step(np.where(avail[..., 5] > 0, 5, np.where(avail[..., 1] > 0, 1, 0)))
            lengths += [infos[i]["episode"]["length"] for i in np.flatnonzero(terminated)]
        assert (min(lengths) == 60) == expect_timeouts, lengths  # 3m's episode limit
        env.close()
    for bad, says in ((-1, "expected a number >= 0, got -1"), ("far", "expected a number, got 'far'")):
        with pytest.raises(ValueError, match=f"field 'enemy_search_range': {says}"):
            make_vec_env("3m", 1, enemy_search_range=bad)


def test_simulation_is_deterministic(battle):
    runs = []
    for _ in range(2):
        b = battle([("stalker", (10, 10)), ("zealot", (11, 12))], [("zealot", (16, 10)), ("zealot", (16, 12))])
        b.attack(0, 2)
        b.attack(1, 3)
        b.loops(80)
        runs.append((b.world.pos.copy(), b.world.hp.copy(), b.world.shield.copy()))
    for x, y in zip(*runs):
        np.testing.assert_array_equal(x, y)


def test_a_unit_killed_in_a_contact_is_not_pushed_after_death(battle):
    # two overlapping marines: the solver pushes them apart; once one dies, its body must stay put
    # (chipmunk would move it once more by the contact correction of its last solve)
    b = battle([("marine", (10, 10))], [("marine", (10.5, 10))])
    w = b.world
    for u in (0, 1):
        b.order(u, Order.STOP)
    b.loops(2)
    w.alive[0, 1], w.hp[0, 1] = False, 0.0
    w.physics.kill(0, 1)
    at_death = w.pos[0, 1].copy()
    b.loops(16)
    np.testing.assert_array_equal(w.pos[0, 1], at_death)
