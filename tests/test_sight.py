"""Sight-range controllers: SW-UCB against a hand-worked sequence, Schedule phases, Fixed, CLI forms."""
import math

import pytest

from smaclite_dsr.sight import (
    Fixed,
    Schedule,
    SightSpec,
    SlidingWindowUCB,
    build_controller,
    check_ranges,
    parse_ranges,
    spec_from_cli,
)


def test_swucb_hand_worked_sequence():
    # ranges 3, 6, 9; c = 1; window w = 4; return_scale 2 (returns are halved before use)
    ucb = SlidingWindowUCB([3, 6, 9], c=1.0, window=4, return_scale=2.0)
    # untried ranges first, in the order given
    assert ucb.select() == 3
    ucb.update(3, 2.0)                              # window: (3: 1.0)
    assert ucb.select() == 6
    ucb.update(6, 0.0)                              # (3: 1.0) (6: 0.0)
    assert ucb.select() == 9
    ucb.update(9, 1.0)                              # (3: 1.0) (6: 0.0) (9: 0.5)
    # e = 3, all N = 1: scores = mean + sqrt(log 3 / 1) = [1, 0, 0.5] + 1.0481
    b = math.sqrt(math.log(3))
    assert ucb.scores() == pytest.approx([1 + b, 0 + b, 0.5 + b])
    assert ucb.select() == 3
    ucb.update(3, 0.0)                              # window full: (3: 1) (6: 0) (9: .5) (3: 0)
    # e = 4: means [0.5, 0, 0.5], N [2, 1, 1]: bonus sqrt(log 4 / N)
    l4 = math.log(4)
    assert ucb.scores() == pytest.approx([0.5 + math.sqrt(l4 / 2), math.sqrt(l4), 0.5 + math.sqrt(l4)])
    assert ucb.select() == 9
    ucb.update(9, 2.0)                              # evicts (3: 1): (6: 0) (9: .5) (3: 0) (9: 1)
    # e = 5, min(e, w) = 4: means [0, 0, 0.75], N [1, 1, 2]
    assert ucb.scores() == pytest.approx([math.sqrt(l4), math.sqrt(l4), 0.75 + math.sqrt(l4 / 2)])
    assert ucb.stats() == {3.0: (0.0, 1), 6.0: (0.0, 1), 9.0: (0.75, 2)}
    assert ucb.select() == 9
    ucb.update(9, 0.0)                              # evicts (6: 0): (9: .5) (3: 0) (9: 1) (9: 0)
    # 6 has left the window: it is untried again, so it goes first
    assert ucb.stats()[6.0][1] == 0
    assert math.isinf(ucb.scores()[1])
    assert ucb.select() == 6
    # evaluation: best window mean (3: 0, 9: 0.5)
    assert ucb.best() == 9


def test_swucb_ties_go_to_the_range_given_first():
    ucb = SlidingWindowUCB([5, 2, 8], c=0.0, window=10)
    for d in (5, 2, 8):
        assert ucb.select() == d
        ucb.update(d, 1.0)
    assert ucb.select() == 5
    assert ucb.best() == 5
    assert SlidingWindowUCB([4, 7]).best() == 4  # no data yet: the first range


def test_swucb_parallel_starts_spread_over_untried_ranges():
    ucb = SlidingWindowUCB([3, 6, 9], window=100)
    assert [ucb.select() for _ in range(5)] == [3, 6, 9, 3, 6]
    ucb.update(6, 1.0)
    assert ucb.select() == 9  # 3 and 9 untried; 9 was selected less recently


def test_swucb_state_dict_continues_identically():
    a = SlidingWindowUCB([1, 2, 3], c=2.0, window=7, return_scale=20.0)
    returns = [3.0, 15.0, 7.0, 0.0, 20.0, 11.0, 4.0, 9.0, 1.0, 18.0]
    for r in returns[:6]:
        a.update(a.select(), r)
    b = SlidingWindowUCB([1, 2, 3], c=2.0, window=7, return_scale=20.0)
    b.load_state_dict(a.state_dict())
    for r in returns[6:]:
        da, db = a.select(), b.select()
        assert da == db
        a.update(da, r)
        b.update(db, r)
    assert a.scores().tolist() == b.scores().tolist()
    with pytest.raises(ValueError, match="does not match"):
        SlidingWindowUCB([1, 2]).load_state_dict(a.state_dict())


def test_swucb_rejects_bad_arguments():
    with pytest.raises(ValueError):
        SlidingWindowUCB([])
    with pytest.raises(ValueError):
        SlidingWindowUCB([3, 3])
    with pytest.raises(ValueError):
        SlidingWindowUCB([3], window=0)
    with pytest.raises(ValueError, match="not one of"):
        SlidingWindowUCB([3, 6]).update(4, 1.0)


def test_schedule_phases():
    s = Schedule([2, 4, 6, 8, 10], t_max=1000)
    assert [s.select(t) for t in (0, 199, 200, 399, 400, 799, 800, 999, 1000, 5000)] == \
        [2, 2, 4, 4, 6, 8, 10, 10, 10, 10]
    s2 = Schedule([2, 4, 6, 8, 10], t_max=1000)
    s2.select(450)
    assert s2.best() == 6
    s2.update(6, 1.0)
    assert s2.stats()[6.0] == (1.0, 1)
    s3 = Schedule([2, 4, 6, 8, 10], t_max=1000)
    s3.load_state_dict(s2.state_dict())
    assert s3.best() == 6


def test_fixed():
    f = Fixed(21, return_scale=20)
    assert f.select(123) == 21 and f.best() == 21 and f.ranges == (21.0,)
    f.update(21, 10.0)
    assert f.stats() == {21.0: (0.5, 1)}


def test_cli_forms_and_variants():
    assert spec_from_cli(sight="21") == SightSpec("fixed", (21.0,))
    dsr = spec_from_cli(dsr="3,6,9,12,15,18,21")
    assert dsr.mode == "dsr" and dsr.ranges == (3, 6, 9, 12, 15, 18, 21) and dsr.variant() == "dsr3-6-9-12-15-18-21"
    # --sight may name the setting of a DSR run when it is the set's largest range (docs/architecture.md's example)
    assert spec_from_cli(sight="21", dsr="3,6,9,12,15,18,21") == dsr
    with pytest.raises(ValueError, match="largest"):
        spec_from_cli(sight="9", dsr="3,6,12")
    with pytest.raises(ValueError, match="not both"):
        spec_from_cli(dsr="3,6", schedule="3,6")
    assert spec_from_cli(schedule="2,4,6,8,10").variant() == "schedule2-4-6-8-10"
    assert spec_from_cli(dsr="2,4,6", ucb_c=1, ucb_window=1000).variant() == "dsr2-4-6_c1_w1000"
    assert spec_from_cli(sight="9").variant() == "sight9"
    assert spec_from_cli().resolved(9.0).variant() == "sight9"
    with pytest.raises(ValueError, match="--dsr"):
        parse_ranges("3,x,9", "--dsr")


def test_build_controller_and_servable_check():
    spec = SightSpec("dsr", (3, 6, 9), ucb_c=1.5, ucb_window=10)
    ucb = build_controller(spec, return_scale=20.0, t_max=100)
    assert isinstance(ucb, SlidingWindowUCB) and ucb.c == 1.5 and ucb.window.size == 10 and ucb.return_scale == 20
    assert isinstance(build_controller(SightSpec("schedule", (1, 2)), 1.0, 100), Schedule)
    assert isinstance(build_controller(SightSpec("fixed", (5,)), 1.0, 100), Fixed)
    check_ranges(spec.ranges, servable=9.0)
    with pytest.raises(ValueError, match="above the maximum sight range 8"):
        check_ranges(spec.ranges, servable=8.0, scenario="lbf-8x8")
