"""The other meta-controllers (D-UCB, SW Thompson sampling, EXP3/EXP3.S, successive halving, learning
progress, R-ed-UCB), per-type DSR (factored, joint) and the sensing cost: hand-worked updates,
synthetic return streams with known answers, checkpoints that continue identically."""
import math

import numpy as np
import pytest

from smaclite_dsr.sight import (
    EXP3,
    AgentGroups,
    CostAware,
    DiscountedUCB,
    FactoredSWUCB,
    JointSWUCB,
    LearningProgress,
    RisingUCB,
    Schedule,
    SensingCost,
    SightSpec,
    SlidingWindowThompson,
    SlidingWindowUCB,
    SuccessiveHalving,
    build_controller,
    parse_per_type,
    parse_ranges,
    spec_from_cli,
)
from smaclite_dsr.sight.streams import RANGES, STREAMS, best_share, means, oracle, oracle_choices, play, rising_means

T = 2000
CONTROLLERS = {
    "swucb": lambda seed: SlidingWindowUCB(RANGES, c=0.5, window=300),
    "ducb": lambda seed: DiscountedUCB(RANGES, gamma=0.995, c=0.5),
    "swts": lambda seed: SlidingWindowThompson(RANGES, sigma=0.1, window=300, seed=seed),
    "exp3s": lambda seed: EXP3(RANGES, gamma=0.1, alpha=0.001, seed=seed),
}


# ----- synthetic streams with known answers ---------------------------------------------------------
@pytest.mark.parametrize("stream", STREAMS)
@pytest.mark.parametrize("name", sorted(CONTROLLERS))
def test_controllers_find_the_best_range_on_known_streams(name, stream):
    # in the last quarter (after the drift, well after the switch) the best range is the last, 9;
    # choosing at random would give 1/3
    floor = {"exp3s": 0.55}.get(name, 0.85)  # EXP3.S pays for its robustness with slower learning
    share_of_uniform = {"exp3s": 0.75}.get(name, 0.5)
    for seed in range(3):
        chosen, regret = play(CONTROLLERS[name](seed), stream, T, seed=seed)
        assert best_share(chosen, stream) > floor, (name, stream, seed)
        mu = means(stream, T)
        uniform = (mu.max(axis=1) - mu.mean(axis=1)).sum()  # the regret of choosing at random
        assert regret < share_of_uniform * uniform, (name, stream, seed)


def test_plain_exp3_does_not_follow_a_switch_but_exp3s_does():
    plain = [best_share(play(EXP3(RANGES, gamma=0.1, seed=s), "switch", T, seed=s)[0], "switch") for s in range(3)]
    shared = [best_share(play(EXP3(RANGES, gamma=0.1, alpha=0.001, seed=s), "switch", T, seed=s)[0], "switch")
              for s in range(3)]
    assert max(plain) < 0.5 < min(shared)
    assert best_share(play(EXP3(RANGES, gamma=0.1, seed=0), "stationary", T)[0], "stationary") > 0.85


@pytest.mark.parametrize("stream", STREAMS)
def test_successive_halving_commits_to_the_best_range_of_each_pass(stream):
    mu = means(stream, T)
    sh = SuccessiveHalving(RANGES, budget=150)
    rng = np.random.default_rng(0)
    committed = []
    for t in range(T):
        d = sh.select(t)
        if sh.committed >= 0:
            committed.append((t, RANGES.index(d)))
        sh.update(d, mu[t, RANGES.index(d)] + 0.1 * rng.standard_normal())
    assert sh.passes >= 5
    # a commitment right after a switch may still back the old best; elsewhere it is the best
    right = [mu[t].argmax() == i for t, i in committed if not (T // 2 <= t < T // 2 + 300)]
    assert np.mean(right) > 0.95


def test_successive_halving_rounds_by_hand():
    # K = 4, budget 8: ceil(log2 4) = 2 rounds; round 1: 8 // (4 * 2) = 1 episode each; round 2:
    # the best 2, 8 // (2 * 2) = 2 each; then the winner for 8 episodes, then a new pass
    sh = SuccessiveHalving([1, 2, 3, 4], budget=8)
    picks = [sh.select() for _ in range(4)]
    assert picks == [1, 2, 3, 4]
    for d, r in zip(picks, [0.1, 0.9, 0.5, 0.7]):
        sh.update(d, r)
    assert sh.survivors.tolist() == [1, 3] and sh.per_range == 2  # ranges 2 and 4
    for d, r in [(2, 0.2), (4, 0.6), (2, 0.3), (4, 0.8)]:
        assert sh.select() == d
        sh.update(d, r)
    assert sh.committed == 3 and sh.best() == 4  # means 0.25 against 0.7
    for _ in range(8):
        assert sh.select() == 4
        sh.update(4, 0.5)
    assert sh.passes == 1 and sh.committed == -1 and sh.survivors.tolist() == [0, 1, 2, 3]


def test_halving_over_a_fine_interval():
    ranges = parse_ranges("1:21:0.5")
    assert len(ranges) == 41 and ranges[0] == 1 and ranges[-1] == 21 and ranges[1] == 1.5
    peak = 7.5  # a return that peaks at d = 7.5 (too little and too much sight both cost)
    sh = SuccessiveHalving(ranges, budget=41 * 6 * 4)
    rng = np.random.default_rng(1)
    while sh.committed < 0:
        d = sh.select()
        sh.update(d, 1 - abs(d - peak) / 20 + 0.02 * rng.standard_normal())
    assert abs(sh.best() - peak) <= 1.0
    with pytest.raises(ValueError, match="interval A:B"):
        parse_ranges("21:1", "--dsr")


def test_ducb_hand_worked():
    u = DiscountedUCB([3, 6], gamma=0.5, c=1.0)
    assert u.select() == 3
    u.update(3, 1.0)                               # N = [1, 0]
    assert u.select() == 6
    u.update(6, 0.0)                               # N = [0.5, 1], S = [0.5, 0]
    u.update(3, 0.5)                               # N = [1.25, 0.5], S = [0.75, 0]
    n = 1.75
    assert u.counts.tolist() == [1.25, 0.5] and u.sums.tolist() == [0.75, 0.0]
    assert u.scores() == pytest.approx([0.6 + math.sqrt(math.log(n) / 1.25), math.sqrt(math.log(n) / 0.5)])
    assert u.best() == 3


def test_exp3_probabilities_by_hand():
    e = EXP3([3, 6, 9], gamma=0.3, seed=0)
    assert e.probabilities() == pytest.approx([1 / 3] * 3)
    e.update(6, 0.5)  # x / p = 1.5: w_6 = exp(0.3 * 1.5 / 3) = exp(0.15)
    w = np.array([1.0, math.exp(0.15), 1.0])
    assert e.probabilities() == pytest.approx(0.7 * w / w.sum() + 0.1)
    e.update(3, 7.0)  # returns are clipped to [0, 1]
    p3 = (0.7 * w / w.sum() + 0.1)[0]
    w[0] *= math.exp(0.3 * (1.0 / p3) / 3)
    assert e.probabilities() == pytest.approx(0.7 * w / w.sum() + 0.1)
    assert e.best() == 3


def test_thompson_draws_come_from_its_own_seed():
    a, b = (SlidingWindowThompson(RANGES, sigma=0.2, window=50, seed=7) for _ in range(2))
    ca, _ = play(a, "stationary", 300, seed=3)
    cb, _ = play(b, "stationary", 300, seed=3)
    np.testing.assert_array_equal(ca, cb)
    c, _ = play(SlidingWindowThompson(RANGES, sigma=0.2, window=50, seed=8), "stationary", 300, seed=3)
    assert not np.array_equal(ca, c)


def test_parallel_starts_spread_over_untried_ranges():
    for ctl in (DiscountedUCB(RANGES), SlidingWindowThompson(RANGES), SuccessiveHalving(RANGES, budget=60)):
        assert sorted(ctl.select() for _ in range(3)) == [3, 6, 9], ctl


# ----- returns that rise with training: learning progress, R-ed-UCB, the rising streams -------------------
def _early_late(t: int) -> np.ndarray:
    """Range 3 rises 0.1 -> 0.6 over episodes 0-1000, then stays; 6 stays at 0.3; 9 stays at 0.1 until
    episode 1500, then rises to 0.9 by episode 3000."""
    return np.array([0.1 + 0.5 * min(t, 1000) / 1000, 0.3, 0.1 + 0.8 * np.clip((t - 1500) / 1500, 0, 1)])


def test_progress_moves_from_the_early_rising_range_to_the_late_one():
    for seed in range(3):
        rng = np.random.default_rng(seed)
        ctl = LearningProgress(RANGES, window=200, epsilon=0.1, seed=seed)
        chosen = []
        for start in range(0, 3500, 10):  # 10 envs start together, as MAPPO's parallel runner
            picks = [ctl.select() for _ in range(10)]
            for j, d in enumerate(picks):
                ctl.update(d, _early_late(start + j)[RANGES.index(d)] + 0.1 * rng.standard_normal())
            chosen += [RANGES.index(d) for d in picks]
        chosen = np.array(chosen)
        # epsilon = 0.1 spreads a fifteenth of the episodes over the other two ranges
        assert np.mean(chosen[200:1000] == 0) > 0.75, seed  # while 3 rises
        assert np.mean(chosen[1800:3000] == 2) > 0.75, seed  # while 9 rises
        assert ctl.best() == 9.0  # by then the best recent mean (0.9 against 0.6 and 0.3)


def test_progress_slope_by_hand():
    ctl = LearningProgress(RANGES, window=3, epsilon=0.0)
    for d, r in ((3, 0.1), (3, 0.3), (6, 0.5), (3, 0.2)):  # at episode indices 0, 1, 2, 3
        ctl.update(d, r)
    # range 3: x = 0, 1, 3, y = 0.1, 0.3, 0.2: sum dx dy = 0.1, sum dx^2 = 42/9, slope 3/140
    q = ctl.progress()
    assert q[0] == pytest.approx(3 / 140) and np.isnan(q[1]) and np.isnan(q[2])
    assert [ctl.select() for _ in range(2)] == [6.0, 9.0]  # no slope yet: tried first, the least recent first
    ctl.update(3, 1.3)  # x = 4; the ring keeps the last 3: x = 1, 3, 4, y = 0.3, 0.2, 1.3
    assert ctl.progress()[0] == pytest.approx(np.polyfit([1, 3, 4], [0.3, 0.2, 1.3], 1)[0])
    assert ctl.best() == 3.0  # recent means: 3 -> (0.3 + 0.2 + 1.3) / 3 = 0.6, 6 -> 0.5
    for d, r in ((6, 0.4), (9, 0.0), (9, 0.5)):
        ctl.update(d, r)
    q = ctl.progress()
    assert int(np.argmax(np.abs(q))) == 2 and ctl.select() == 9.0  # 0.5 per episode against 0.28 and -1/30
    with pytest.raises(ValueError, match="window K must be an integer >= 2"):
        LearningProgress(RANGES, window=1)


def test_rising_picks_the_range_of_highest_projected_value_by_hand():
    ctl = RisingUCB(RANGES, epsilon=0.5, sigma=0.0)
    for d, r in ((3, .5), (6, .1), (9, .6), (3, .5), (6, .2), (9, .6), (3, .5), (6, .3), (3, .5), (6, .4)):
        ctl.update(d, r)
    # t = 11. Range 3: N = 4, h = 2, flat: mu = 0.5. Range 6: N = 4, h = 2, last 0.3, 0.4 at l = 3, 4,
    # slope (X_l - X_{l-2}) / 2 = 0.1: mu = ((0.3 + 8 * 0.1) + (0.4 + 7 * 0.1)) / 2 = 1.1. Range 9: N = 2,
    # h = 1, flat: mu = 0.6. The lowest recent mean (0.35) has the highest projected value.
    np.testing.assert_allclose(ctl.scores(), [0.5, 1.1, 0.6])
    assert ctl.select() == 6.0
    assert ctl.best() == 9.0  # evaluation: the best mean of the last h returns (0.6 against 0.5 and 0.35)
    # sigma = 0.1: beta = 0.1 (t - N + h - 1) sqrt(10 * 4 log t / h^3), 8 sqrt(5 log 11) / 10 for N = 4,
    # 9 sqrt(40 log 11) / 10 for range 9 (N = 2, h = 1), whose few returns make it the most uncertain
    bonus = RisingUCB(RANGES, epsilon=0.5, sigma=0.1)
    bonus.load_state_dict({**ctl.state_dict(), "sigma": 0.1})
    np.testing.assert_allclose(bonus.scores(), [3.2700658607612, 3.8700658607612, 9.4142955951492])
    assert bonus.select() == 9.0
    fresh = RisingUCB(RANGES, epsilon=0.25)  # h = 0 until 4 returns: untried, spread over the ranges
    assert sorted(fresh.select() for _ in range(3)) == [3, 6, 9]
    with pytest.raises(ValueError, match=r"epsilon must be in \(0, 1/2\]"):
        RisingUCB(RANGES, epsilon=0.6)


def test_rising_streams_and_their_oracle():
    # a range's mean grows with its own plays and, by beta, with the others' (one shared policy)
    np.testing.assert_allclose(rising_means("rising", np.array([100, 0, 0]), 5000),
                               [0.6 * (1 - math.exp(-100 / 80)), 0.75 * (1 - math.exp(-70 / 400)),
                                0.95 * (1 - math.exp(-70 / 1200))])
    total, order, switches = oracle("rising", 5000)
    assert order == (0, 1, 2) and switches == (750, 2050)  # small early, large late
    n = np.zeros(3, dtype=np.int64)
    replay = 0.0
    for i in oracle_choices("rising", 5000):  # the closed form equals the sum along its plays
        replay += rising_means("rising", n, 5000)[i]
        n[i] += 1
    assert replay == pytest.approx(total)
    assert oracle("late", 5000)[1:] == ((0, 1, 2), (1400, 5000))  # never worth training range 9
    _, regret = play(Schedule(RANGES, 5000), "late", 5000)
    assert regret > 300  # the hand schedule's thirds are wrong there


# ----- checkpoints -----------------------------------------------------------------------------------
FACTORIES = {
    "ducb": lambda: DiscountedUCB(RANGES, gamma=0.9),
    "swts": lambda: SlidingWindowThompson(RANGES, window=20, seed=1),
    "exp3": lambda: EXP3(RANGES, alpha=0.01, seed=2),
    "halving": lambda: SuccessiveHalving(RANGES, budget=12),
    "progress": lambda: LearningProgress(RANGES, window=5, epsilon=0.3, seed=3),
    "rising": lambda: RisingUCB(RANGES, epsilon=0.25, sigma=0.05),
    "factored": lambda: FactoredSWUCB({"marine": RANGES, "medivac": (6, 9)}, c=0.5, window=20),
    "joint": lambda: JointSWUCB({"marine": RANGES, "medivac": (6, 9)}, c=0.5, window=20),
    "cost": lambda: CostAware(SlidingWindowUCB(RANGES, c=0.5), SensingCost("area", 0.01), 1.0),
}


@pytest.mark.parametrize("name", sorted(FACTORIES))
def test_state_dict_continues_identically(name):
    rng = np.random.default_rng(0)
    returns = rng.random(80)
    a = FACTORIES[name]()
    for r in returns[:40]:
        a.update(a.select(), r)
    b = FACTORIES[name]()
    b.load_state_dict(a.state_dict())
    for r in returns[40:]:
        da, db = a.select(), b.select()
        assert da == db
        a.update(da, r)
        b.update(db, r)
    assert a.best() == b.best()
    assert str(a.stats()) == str(b.stats())  # as text: NaN (a range left out of the window) equals NaN
    other = FACTORIES["ducb" if name != "ducb" else "swts"]()
    with pytest.raises(ValueError, match="does not match"):
        other.load_state_dict(a.state_dict())


# ----- per-type DSR ------------------------------------------------------------------------------------
def test_factored_tells_every_group_the_team_return():
    f = FactoredSWUCB({"marine": (3, 6), "medivac": (6, 9, 12)}, c=1.0, window=10, return_scale=2.0)
    assert f.groups == ("marine", "medivac") and f.ranges == (3, 6, 9, 12)
    # group 1 lists its set rotated by one place: (9, 12, 6)
    assert [f.select() for _ in range(3)] == [(3, 9), (6, 12), (3, 6)]
    for choice, r in zip([(3, 9), (6, 12), (3, 6)], [2.0, 0.0, 1.0]):
        f.update(choice, r)
    # marine: 3 -> (1.0, 0.5), 6 -> 0; medivac: 9 -> 1, 12 -> 0, 6 -> 0.5 (returns halved)
    assert f.stats() == {"marine_d3": (0.75, 2), "marine_d6": (0.0, 1), "medivac_d9": (1.0, 1),
                         "medivac_d12": (0.0, 1), "medivac_d6": (0.5, 1)}
    assert f.best() == (3, 9)
    with pytest.raises(ValueError, match="one range per group"):
        f.update((3,), 1.0)


def test_factored_groups_with_one_set_are_not_shared_dsr():
    # without the rotation, two SW-UCBs with one set told one return would choose alike for ever
    f = FactoredSWUCB({"stalker": RANGES, "zealot": RANGES}, c=0.5, window=300)
    rng = np.random.default_rng(0)
    picks = []
    for _ in range(300):
        choice = f.select()
        picks.append(choice)
        f.update(choice, 0.1 * choice[0] / 9 + 0.5 * choice[1] / 9 + 0.05 * rng.standard_normal())
    assert picks[:3] == [(3, 6), (6, 9), (9, 3)]
    assert np.mean([a != b for a, b in picks]) > 0.2 and f.best()[1] == 9


def test_joint_is_swucb_over_the_product():
    j = JointSWUCB({"marine": (3, 6), "medivac": (6, 9)}, c=0.0, window=10)
    assert j.arms == [(3, 6), (3, 9), (6, 6), (6, 9)]
    firsts = [j.select() for _ in range(4)]
    assert firsts == j.arms  # untried arms first, in product order
    for arm, r in zip(firsts, [0.1, 0.2, 0.9, 0.3]):
        j.update(arm, r)
    assert j.select() == (6, 6) and j.best() == (6, 6)
    assert j.stats()["joint_marine6_medivac6"] == (0.9, 1)
    with pytest.raises(ValueError, match="not a combination"):
        j.update((3, 12), 1.0)


def test_joint_finds_the_best_pair_of_a_coordination_game():
    # the team does well only when both groups see far, or both near: the joint controller settles on
    # the best pair, (9, 9)
    payoff = {(3, 3): 0.6, (3, 9): 0.0, (9, 3): 0.0, (9, 9): 1.0}
    rng = np.random.default_rng(0)
    ctl = JointSWUCB({"marine": (3, 9), "medivac": (3, 9)}, c=0.3, window=400)
    picks = []
    for _ in range(1500):
        arm = ctl.select()
        picks.append(arm)
        ctl.update(arm, payoff[tuple(arm)] + 0.05 * rng.standard_normal())
    assert np.mean([p == (9, 9) for p in picks[-500:]]) > 0.9 and ctl.best() == (9, 9)


def test_agent_groups_map_types_and_slots():
    g = AgentGroups(("marine", "agent2"), ("marine", "medivac"), 3)
    types = np.array([[0, 0, 1], [0, -1, 1]])
    np.testing.assert_array_equal(g.of(types), [[0, 0, 1], [0, -1, 1]])
    np.testing.assert_array_equal(g.agent_ranges(np.array([[3.0, 9.0], [6.0, 12.0]]), types, fill=99),
                                  [[3, 3, 9], [6, 99, 12]])
    assert g.shares(types) == pytest.approx([(2 / 3 + 1 / 2) / 2, (1 / 3 + 1 / 2) / 2])
    with pytest.raises(ValueError, match="agent 1 is a medivac, which no per-type sight group names"):
        AgentGroups(("marine",), ("marine", "medivac"), 2).of(np.array([[0, 1]]))
    with pytest.raises(ValueError, match="'zergling': MMM2 has no such unit type or agent"):
        AgentGroups(("zergling",), ("marine",), 2, "MMM2")


# ----- the sensing cost --------------------------------------------------------------------------------
def test_cost_enters_the_objective():
    # return_scale 20: a return of 20 scales to 1; lambda 0.01 with area cost: d = 9 costs 0.81
    ctl = CostAware(SlidingWindowUCB((3, 9), c=0.0, window=10, return_scale=20.0), SensingCost("area", 0.01), 20.0)
    ctl.update(3, 16.0)
    ctl.update(9, 20.0)
    assert ctl.stats() == {3.0: (pytest.approx(0.8 - 0.09), 1), 9.0: (pytest.approx(1.0 - 0.81), 1)}
    assert ctl.best() == 3  # without the cost, 9 would be best
    per = SensingCost("range", 0.1, shares=[0.75, 0.25])
    assert per.of((4, 8)) == pytest.approx(0.75 * 4 + 0.25 * 8)
    table = SensingCost("table", 1.0, {3: 0.2, 9: 0.5})
    assert table.of(9) == 0.5
    with pytest.raises(ValueError, match="no cost for range 6"):
        table.of(6)


def test_cost_trades_sight_for_return_on_a_stream():
    # stationary stream: 9 beats 6 by 0.2 and 6 beats 3 by 0.2; a range cost of lambda = 0.02 per
    # unit of d costs 0.06 per step of 3: 9 stays best; lambda = 0.1 costs 0.3 per step: 3 is best
    for lam, answer in ((0.02, 2), (0.1, 0)):
        ctl = CostAware(SlidingWindowUCB(RANGES, c=0.5, window=300), SensingCost("range", lam), 1.0)
        chosen, _ = play(ctl, "stationary", T)
        assert np.mean(chosen[-500:] == answer) > 0.7 and ctl.best() == RANGES[answer], lam


# ----- specs, CLI forms ---------------------------------------------------------------------------------
def test_specs_build_every_controller():
    built = {c: build_controller(SightSpec("dsr", RANGES, controller=c), 20.0, 100, seed=1)
             for c in ("swucb", "ducb", "swts", "exp3", "halving", "progress", "rising")}
    assert [type(v).__name__ for v in built.values()] == ["SlidingWindowUCB", "DiscountedUCB", "SlidingWindowThompson",
                                                          "EXP3", "SuccessiveHalving", "LearningProgress", "RisingUCB"]
    spec = SightSpec.from_flat(dict(mode="dsr", ranges=RANGES, controller="rising", rising_epsilon=0.1,
                                    rising_sigma=0.01))
    ctl = build_controller(spec, 20.0, 100)
    assert (ctl.epsilon, ctl.sigma, ctl.return_scale) == (0.1, 0.01, 20.0)
    assert spec.variant() == "dsr3-6-9_risinge0.1s0.01"
    assert (SightSpec.from_flat(dict(mode="dsr", ranges=RANGES, controller="progress", progress_window=50)).variant()
            == "dsr3-6-9_progressk50")
    spec = spec_from_cli(per_type=["marine=3,6,9", "medivac=6,9,12"], joint=True, cost="area", cost_lambda=0.001)
    assert spec.ranges == (3, 6, 9, 12) and spec.groups == {"marine": (3, 6, 9), "medivac": (6, 9, 12)}
    assert spec.variant() == "dsrtype_marine3-6-9_medivac6-9-12_joint_cost-area0.001"
    ctl = build_controller(spec, 20.0, 100, group_shares=[0.9, 0.1])
    assert isinstance(ctl, CostAware) and isinstance(ctl.inner, JointSWUCB) and ctl.groups == ("marine", "medivac")
    assert (SightSpec.from_flat(dict(mode="dsr", ranges=RANGES, controller="ducb", ducb_gamma=0.99)).variant()
            == "dsr3-6-9_ducbg0.99")
    assert SightSpec.from_flat({**SightSpec("dsr", RANGES).to_dict(), "ranges": (),
                                "per_type": {"a": [1, 2]}}).per_type == (("a", (1, 2)),)


@pytest.mark.parametrize("kwargs, message", [
    (dict(mode="fixed", ranges=(9,), controller="ducb"), "needs mode dsr"),
    (dict(mode="dsr", ranges=RANGES, cost_lambda=0.1), "needs a cost"),
    (dict(mode="fixed", ranges=(9,), cost="area"), "mode 'fixed' has none"),
    (dict(mode="dsr", ranges=RANGES, cost="table", cost_table=((3, 1),)), "no cost for range"),
    (dict(mode="dsr", ranges=RANGES, joint=True), "joint needs per-type"),
    (dict(mode="dsr", per_type=(("marine", (3,)),), controller="exp3"), "per-type DSR is SW-UCB"),
    (dict(mode="dsr", ranges=RANGES, exp3_alpha=1.0), "exp3_alpha"),
    (dict(mode="dsr", ranges=RANGES, controller="progress", progress_window=1), "progress_window must be at least 2"),
    (dict(mode="dsr", ranges=RANGES, progress_epsilon=1.5), r"progress_epsilon must be in \[0, 1\], got 1.5"),
    (dict(mode="dsr", ranges=RANGES, rising_epsilon=0.7), r"rising_epsilon must be in \(0, 0.5\], got 0.7"),
    (dict(mode="dsr", ranges=RANGES, rising_sigma=-1), "rising_sigma must be >= 0, got -1"),
    (dict(mode="schedule", ranges=RANGES, controller="rising"), "controller 'rising' chooses among ranges"),
])
def test_bad_specs_are_rejected_by_name(kwargs, message):
    with pytest.raises(ValueError, match=message):
        SightSpec.from_flat(kwargs)


def test_per_type_cli_form():
    assert parse_per_type(["marine=3,6,9", "agent2=1:3"]) == (("marine", (3, 6, 9)), ("agent2", (1, 2, 3)))
    with pytest.raises(ValueError, match="GROUP=D1,D2"):
        parse_per_type(["marine:3,6"])
    with pytest.raises(ValueError, match="given twice"):
        parse_per_type(["marine=3", "marine=6"])
    with pytest.raises(ValueError, match="--dsr-joint needs --dsr-per-type"):
        spec_from_cli(dsr="3,6", joint=True)
    with pytest.raises(ValueError, match="not both"):
        spec_from_cli(dsr="3,6", per_type=["marine=3"])
