"""The progress line: no time left promised before the run's steady pace is known, then the rate since."""
from smaclite_dsr.train.progress import Progress, format_duration


def test_eta_waits_for_the_steady_pace_then_uses_its_rate():
    bar = Progress(total=10_000, enabled=False)
    bar.t0 = 0.0
    # fast steps before learning starts: no estimate, however fast they were
    assert bar.eta_seconds(2_000, now=1.0) == float("inf")
    assert "eta ..." in bar.line(2_000, "test -", now=1.0)
    bar.steady_t, bar.steady_n = 1.0, 2_000  # as steady(2_000) at t = 1 s
    # 1,000 steps in the next 10 s: 100 steps/s, 7,000 steps left
    assert bar.eta_seconds(3_000, now=11.0) == 70.0
    assert "eta 1m10s" in bar.line(3_000, "test return 0.1", now=11.0)
    bar.steady(5_000)  # only the first call marks the start of the steady part
    assert bar.steady_n == 2_000


def test_durations():
    assert format_duration(42) == "42s" and format_duration(185) == "3m05s"
    assert format_duration(7620) == "2h07m" and format_duration(float("inf")) == "?"
