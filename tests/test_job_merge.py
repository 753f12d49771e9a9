"""The pieces of the job merge against hand-made truth: the clock model, window means and
motion from a depth log, legs and duplicates, the in/out tolerances."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta

import numpy as np
import pytest

from boretrace.errors import InputError
from boretrace.job.clock import fit_clock
from boretrace.job.depth import DepthLog, window_stats
from boretrace.job.folder import ClockCheck
from boretrace.job.inout import InOutTolerances, compare_legs
from boretrace.job.merge import assign_legs, duplicate_depths

T = datetime(2026, 5, 1, tzinfo=UTC)


def check(true_s: float, tool_s: float) -> ClockCheck:
    return ClockCheck(T + timedelta(seconds=true_s), T + timedelta(seconds=tool_s))


def test_two_clock_checks_give_offset_and_drift_exactly():
    # tool = true + 12 s + 200 ppm · (true − 0)
    clock = fit_clock([check(0.0, 12.0), check(10_000.0, 10_014.0)])
    true = np.array([0.0, 2500.0, 10_000.0, 15_000.0])
    tool = true + 12.0 + 2e-4 * true
    assert clock.to_true(T.timestamp() + tool) - T.timestamp() == pytest.approx(true, abs=1e-6)
    assert clock.drift_ppm == pytest.approx(200.0, rel=1e-9)
    assert "12.000 s ahead" in clock.describe()


def test_more_checks_are_fitted_and_fewer_mean_less():
    checks = [check(t, t - 5.0 + 1e-4 * t + e) for t, e in ((0, 0.01), (5e3, -0.02), (1e4, 0.01))]
    three = fit_clock(checks)
    assert three.drift_ppm == pytest.approx(100.0, abs=5.0)
    one = fit_clock(checks[:1])
    assert one.rate == 1.0 and one.offset_s == pytest.approx(4.99, abs=1e-6)
    assert "behind" in one.describe() and "drift unknown" in one.describe()
    none = fit_clock([])
    assert none.to_true(123.0) == 123.0 and "as they are" in none.describe()


def test_impossible_clock_checks_are_refused():
    with pytest.raises(InputError, match="drift of 10000 ppm"):
        fit_clock([check(0.0, 0.0), check(1000.0, 1010.0)])
    with pytest.raises(InputError, match="same tool time"):
        fit_clock([check(0.0, 5.0), check(100.0, 5.0)])


def ramp_log() -> DepthLog:
    """Still at 100 m for 100 s, down at 0.5 m/s for 100 s, still at 150 m (1 Hz samples)."""
    t = np.arange(0.0, 301.0)
    d = np.interp(t, [0, 100, 200, 300], [100, 100, 150, 150])
    return DepthLog("log.csv", t, d, None)


def test_window_mean_is_the_exact_mean_of_the_depth_curve():
    log = ramp_log()
    stats = window_stats(log, [10.0, 120.5, 80.0, 150.0], [70.0, 160.5, 140.0, 150.0])
    # still; on the ramp (mean at the mid-time); half still half ramp; a zero-width window
    assert stats.depth_m[0] == pytest.approx(100.0)
    assert stats.depth_m[1] == pytest.approx(100.0 + 0.5 * 40.5)
    assert stats.depth_m[2] == pytest.approx((20 * 100 + 40 * 110) / 60.0)
    assert stats.depth_m[3] == pytest.approx(125.0)
    assert stats.speed_m_s == pytest.approx([0.0, 0.5, 0.5, 0.5])
    assert stats.span_m == pytest.approx([0.0, 20.0, 20.0, 0.0])
    assert np.all(stats.inside) and np.all(stats.gap_s == 1.0)


def test_window_motion_outside_and_gaps():
    t = np.array([0.0, 10.0, 60.0, 70.0, 200.0])
    d = np.array([50.0, 50.0, 50.0, 50.2, 50.2])
    speed = np.array([0.0, 0.0, 0.3, 0.0, 0.0])  # the winch's own speed log sees a jerk
    log = DepthLog("log.csv", t, d, speed)
    stats = window_stats(log, [0.0, 100.0, 150.0, 5.0], [40.0, 160.0, 260.0, 15.0])
    assert stats.speed_m_s[0] == pytest.approx(0.3 * 30 / 50)  # interpolated at the end
    assert stats.span_m[1] == pytest.approx(0.0) and stats.gap_s[1] == 130.0
    assert list(stats.inside) == [True, True, False, True]
    assert np.isnan(stats.depth_m[2])
    assert stats.gap_s[3] == 50.0 and stats.speed_m_s[3] == pytest.approx(0.03)


def test_legs_turn_at_the_deepest_record_and_duplicates_are_the_later_ones():
    md = np.array([np.nan, 100.0, 200.0, 200.3, 300.0, 200.1, 100.0, 99.8])
    end = np.arange(len(md), dtype=float)
    good = np.isfinite(md)
    legs = assign_legs(md, end, good)
    assert list(legs) == ["", "in", "in", "in", "in", "out", "out", "out"]
    # a bad record deeper than the bottom station (the winch overran) does not move the turn
    overrun = assign_legs(np.r_[md, 350.0], np.r_[end, 5.5], np.r_[good, False])
    assert list(overrun[1:]) == [*legs[1:], "out"]
    dup = duplicate_depths(md, end, legs, good, 0.5)
    assert list(np.flatnonzero(dup)) == [3, 7]  # 200.3 after 200 (in), 99.8 after 100 (out)


def test_in_out_tolerances_per_pair():
    tol = InOutTolerances()
    # pairs: (in inc, out inc, in azi, out azi): pass/fail on inclination, high- and
    # low-inclination azimuth tolerances, and near vertical where azimuth is not compared
    cases = [
        (20.0, 20.2, 100.0, 100.9, "pass"),
        (20.0, 20.25, 100.0, 100.0, "fail"),
        (20.0, 20.0, 359.5, 0.6, "fail"),  # 1.1° through north
        (5.0, 5.1, 10.0, 14.5, "pass"),
        (5.0, 5.1, 10.0, 15.5, "fail"),
        (1.0, 1.1, 10.0, 100.0, "pass"),
    ]
    n = len(cases)
    md = np.concatenate([100.0 * np.arange(1, n + 1), 100.0 * np.arange(1, n + 1) + 0.4])
    inc = np.array([c[0] for c in cases] + [c[1] for c in cases])
    azi = np.array([c[2] for c in cases] + [c[3] for c in cases])
    legs = np.array(["in"] * n + ["out"] * n, dtype=object)
    seq = np.arange(2 * n)
    result = compare_legs(seq, md, inc, azi, legs, np.ones(2 * n, bool), tol)
    assert list(result.pairs["result"]) == [c[4] for c in cases]
    assert list(result.pairs["record_in"]) == list(range(n))
    assert list(result.pairs["azi_compared"]) == [True] * 5 + [False]
    assert result.status == "fail" and result.summary()["failed"] == 3
    far = compare_legs(seq, md + np.r_[np.zeros(n), np.full(n, 5.0)], inc, azi, legs,
                       np.ones(2 * n, bool), tol)  # fmt: skip
    assert far.status == "not compared" and far.summary()["pairs"] == 0


def test_window_stats_against_brute_force_across_changes_of_winch_speed():
    """Windows that start or end exactly on samples and straddle changes of winch speed
    between samples: the window mean against a fine numerical integral of the piecewise
    linear log, speed and gap against the intervals the window overlaps, span against the
    samples inside plus the interpolated ends."""
    from boretrace.job.depth import DepthLog, window_stats

    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.5, 3.0, 60))
    t -= t[0]
    d = np.cumsum(rng.choice([0.0, 0.0, 0.5, 2.0, -1.0], 60))  # stops, runs, pulls
    log = DepthLog("log", t, d, None)
    slope, dt = np.abs(np.diff(d) / np.diff(t)), np.diff(t)
    for _ in range(2000):
        a = t[rng.integers(0, 59)] if rng.random() < 0.3 else rng.uniform(t[0], t[-1])
        b = min(a + rng.uniform(0.0, 8.0), t[-1])
        if rng.random() < 0.3 and b < t[-1]:
            b = t[np.searchsorted(t, b)]
        stats = window_stats(log, [a], [b])
        x = np.linspace(a, b, 20001)
        y = np.interp(x, t, d)
        mean = np.trapezoid(y, x) / (b - a) if b > a else y[0]
        assert stats.depth_m[0] == pytest.approx(mean, abs=1e-7)
        overlap = [i for i in range(59) if min(b, t[i + 1]) - max(a, t[i]) > 0]
        overlap = overlap or [int(np.clip(np.searchsorted(t, a, "right") - 1, 0, 58))]
        assert stats.speed_m_s[0] == pytest.approx(slope[overlap].max())
        assert stats.gap_s[0] == pytest.approx(dt[overlap].max())
        inside = np.concatenate([d[(t >= a) & (t <= b)], np.interp([a, b], t, d)])
        assert stats.span_m[0] == pytest.approx(inside.max() - inside.min(), abs=1e-12)
