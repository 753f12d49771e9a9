"""Interpolation on the minimum-curvature arcs: exact on a known circle, equal to the
kernel at stations, consistent with re-surveying, and every TVD crossing of wells that
turn back up (S-shaped, horizontal with undulations)."""

import numpy as np
import pytest

from boretrace.trajectory.interpolate import arcs, at_md, at_tvd, position_at_md
from boretrace.trajectory.mincurve import minimum_curvature


def circle(kappa, n=30, step=30.0):
    """A circle in an inclined plane, sampled at stations, with its exact functions."""
    t0 = np.array([0.2, 0.5, 0.8])
    t0 /= np.linalg.norm(t0)
    u0 = np.cross(t0, [1.0, 0.0, 0.0])
    u0 /= np.linalg.norm(u0)

    def tangent(s):
        phi = kappa * np.asarray(s)[:, None]
        return np.cos(phi) * t0 + np.sin(phi) * u0

    def position(s):
        phi = kappa * np.asarray(s)[:, None]
        return (np.sin(phi) * t0 + (1 - np.cos(phi)) * u0) / kappa

    md = np.arange(n) * step
    t = tangent(md)
    inc = np.degrees(np.arctan2(np.hypot(t[:, 0], t[:, 1]), t[:, 2]))
    azi = np.degrees(np.arctan2(t[:, 1], t[:, 0])) % 360
    return md, inc, azi, tangent, position


def random_well(seed, n=200):
    rng = np.random.default_rng(seed)
    md = np.concatenate([[0.0], np.cumsum(rng.uniform(5, 60, n - 1))])
    inc = np.clip(5 + np.cumsum(rng.normal(0, 3, n)), 0.5, 175)
    azi = np.cumsum(rng.normal(0, 6, n)) % 360
    return md, inc, azi


@pytest.mark.parametrize("kappa", [np.radians(3.0) / 30, np.radians(20.0) / 30])
def test_interpolation_is_exact_on_a_circle(kappa):
    md, inc, azi, tangent, position = circle(kappa)
    q = np.linspace(0, md[-1], 2001)
    pos, qi, qa = at_md(arcs(md, inc, azi), q)
    assert pos == pytest.approx(position(q), abs=1e-9)
    t = tangent(q)
    assert qi == pytest.approx(
        np.degrees(np.arctan2(np.hypot(t[:, 0], t[:, 1]), t[:, 2])), abs=1e-9
    )
    diff = (qa - np.degrees(np.arctan2(t[:, 1], t[:, 0])) + 180) % 360 - 180
    assert np.abs(diff).max() < 1e-9


def test_at_the_stations_interpolation_is_the_kernel():
    md, inc, azi = random_well(1)
    tie = np.array([10.0, -20.0, 300.0])
    a = arcs(md, inc, azi, tie)
    pos, qi, qa = at_md(a, md)
    kernel, _ = minimum_curvature(md, inc, azi, tie)
    assert pos == pytest.approx(kernel, abs=1e-9)
    assert qi == pytest.approx(inc, abs=1e-9)
    assert np.abs((qa - azi + 180) % 360 - 180).max() < 1e-8


def test_resurveying_at_interpolated_points_reproduces_the_path():
    """Sub-arcs of an arc are arcs: minimum curvature on a denser re-survey that keeps every
    original station gives the same positions as interpolating."""
    md, inc, azi = random_well(2)
    a = arcs(md, inc, azi)
    dense = np.unique(np.concatenate([md, np.random.default_rng(3).uniform(0, md[-1], 3000)]))
    pos, qi, qa = at_md(a, dense)
    again, _ = minimum_curvature(dense, qi, qa)
    assert again == pytest.approx(pos, abs=1e-8)


def test_query_order_and_duplicates_do_not_matter():
    md, inc, azi = random_well(4, n=30)
    a = arcs(md, inc, azi)
    q = np.random.default_rng(5).uniform(md[0], md[-1], 500)
    q[::7] = q[3]
    pos, qi, qa = at_md(a, q)
    order = np.argsort(q)
    sorted_pos, sorted_i, sorted_a = at_md(a, q[order])
    assert pos[order] == pytest.approx(sorted_pos, abs=0)
    assert qi[order] == pytest.approx(sorted_i, abs=0)
    assert qa[order] == pytest.approx(sorted_a, abs=0)
    assert position_at_md(a, q) == pytest.approx(pos, abs=0)


def test_straight_intervals_interpolate_linearly():
    md = np.array([0.0, 100.0, 250.0])
    inc, azi = np.full(3, 37.0), np.full(3, 123.0)
    q = np.array([0.0, 33.3, 100.0, 180.0, 250.0])
    pos, qi, qa = at_md(arcs(md, inc, azi), q)
    i, a = np.radians(37.0), np.radians(123.0)
    d = np.array([np.sin(i) * np.cos(a), np.sin(i) * np.sin(a), np.cos(i)])
    assert pos == pytest.approx(q[:, None] * d, abs=1e-12)
    assert qi == pytest.approx(37.0, abs=1e-12) and qa == pytest.approx(123.0, abs=1e-12)


def test_md_outside_the_survey_or_not_finite_is_refused():
    md, inc, azi = random_well(6, n=10)
    a = arcs(md, inc, azi)
    for bad in ([-1.0], [md[-1] + 1e-6], [np.nan]):
        with pytest.raises(ValueError, match="MD"):
            at_md(a, bad)


def vertical_plane_well(inc_deg, step=30.0, azi=45.0):
    """A well in the vertical plane of ``azi``; exact TVD from the piecewise-circular profile."""
    md = np.arange(len(inc_deg)) * step
    return md, np.asarray(inc_deg, dtype=float), np.full(len(inc_deg), azi)


def exact_tvd_crossings(md, inc_deg, target):
    """In a vertical plane each interval has inclination linear in MD (a circle):
    TVD(s) = TVD1 + (sin I(s) − sin I1)/k, solved for every crossing by fine bracketing."""
    i = np.radians(inc_deg)
    found = []
    tvd1 = 0.0
    for k in range(len(md) - 1):
        length = md[k + 1] - md[k]
        rate = (i[k + 1] - i[k]) / length
        s = np.linspace(0, length, 20001)
        if rate == 0:
            tvd = tvd1 + s * np.cos(i[k])
        else:
            tvd = tvd1 + (np.sin(i[k] + rate * s) - np.sin(i[k])) / rate
        f = tvd - target
        for j in np.flatnonzero(np.sign(f[:-1]) * np.sign(f[1:]) < 0):
            found.append(md[k] + s[j] - f[j] * (s[j + 1] - s[j]) / (f[j + 1] - f[j]))
        tvd1 = tvd[-1]
    return np.array(found)


def test_every_tvd_crossing_of_an_s_shaped_well_that_turns_back_up():
    # builds past horizontal (goes up), drops back below horizontal (goes down again)
    inc = [0, 20, 50, 80, 100, 115, 120, 110, 90, 70, 50, 30, 10]
    md, inc, azi = vertical_plane_well(inc)
    a = arcs(md, inc, azi)
    tvd = a.pos[:, 2]
    # going up from station 4 (inc 100) to station 8 (inc 90): between the two, the well is
    # crossed three times: on the way down, on the way up, and down again
    target = 0.5 * (tvd[4] + tvd[8])
    got = at_tvd(a, target)
    want = exact_tvd_crossings(md, inc, target)
    assert len(want) == 3
    assert got == pytest.approx(want, abs=1e-6)
    pos, _, _ = at_md(a, got)
    assert pos[:, 2] == pytest.approx(target, abs=1e-9)


def test_tvd_crossings_of_an_undulating_horizontal_well():
    inc = [0, 30, 60, 88, 92, 88, 92, 88, 92]
    md, inc, azi = vertical_plane_well(inc, step=60.0, azi=300.0)
    a = arcs(md, inc, azi)
    mid = 0.5 * (a.pos[4, 2] + a.pos[5, 2])
    got = at_tvd(a, mid)
    want = exact_tvd_crossings(md, inc, mid)
    assert len(want) >= 4
    assert got == pytest.approx(want, abs=1e-6)


def test_tvd_at_a_station_is_one_crossing_and_unreached_is_none():
    md, inc, azi = random_well(7, n=20)
    inc = np.clip(inc, 1, 80)  # monotonic TVD
    a = arcs(md, inc, azi)
    assert at_tvd(a, a.pos[5, 2]) == pytest.approx([md[5]], abs=1e-9)
    assert at_tvd(a, a.pos[-1, 2] + 1.0).size == 0
    assert at_tvd(a, 0.0) == pytest.approx([0.0], abs=1e-12)


def test_tvd_crossing_on_straight_and_touching_intervals():
    md, inc, azi = vertical_plane_well([30, 30, 30])
    a = arcs(md, inc, azi)
    assert at_tvd(a, 40.0) == pytest.approx([40.0 / np.cos(np.radians(30))], abs=1e-9)
    # 80 → 100 → 80 in a vertical plane: deepest at MD 15 (inc 90), back to TVD 0 at 30,
    # shallowest at 45, TVD 0 again at 60
    md, inc, azi = vertical_plane_well([80, 100, 80])
    a = arcs(md, inc, azi)
    k = np.radians(20.0) / 30.0
    deepest = (1.0 - np.sin(np.radians(80))) / k
    assert at_tvd(a, deepest) == pytest.approx([15.0], abs=1e-4)  # touched once
    assert at_tvd(a, 0.0) == pytest.approx([0.0, 30.0, 60.0], abs=1e-9)
    assert at_tvd(a, 0.5 * deepest) == pytest.approx(
        exact_tvd_crossings(md, inc, 0.5 * deepest), abs=1e-6
    )
