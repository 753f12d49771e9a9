"""The inverse (positions → MD, inclination, azimuth) by fitting circular arcs: round trips
through minimum curvature, the first-tangent estimate, and the welleng peer."""

import numpy as np
import pytest
from welleng.utils import survey_from_positions as welleng_inverse

from boretrace.trajectory.inverse import first_tangent, survey_from_positions
from boretrace.trajectory.mincurve import minimum_curvature, unit_tangent


def random_well(seed, n=300):
    rng = np.random.default_rng(seed)
    md = 50.0 + np.concatenate([[0.0], np.cumsum(rng.uniform(5, 60, n - 1))])
    inc = np.clip(10 + np.cumsum(rng.normal(0, 3, n)), 2, 170)
    azi = np.cumsum(rng.normal(0, 6, n)) % 360
    return md, inc, azi


def azimuth_error(a, b):
    return np.abs((np.asarray(a) - b + 180) % 360 - 180).max()


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_round_trip_with_the_first_direction_given(seed):
    md, inc, azi = random_well(seed)
    pos, _ = minimum_curvature(md, inc, azi, (5.0, -3.0, 40.0))
    got_md, got_inc, got_azi = survey_from_positions(pos, inc[0], azi[0], md0_m=md[0])
    assert got_md == pytest.approx(md, abs=1e-8)
    assert got_inc == pytest.approx(inc, abs=1e-7)
    assert azimuth_error(got_azi, azi) < 1e-6


def test_first_tangent_of_a_constant_curvature_start_is_exact():
    # the first three stations on one arc: constant build and turn of a circle
    rng = np.random.default_rng(9)
    t0 = unit_tangent(25.0, 140.0)
    u0 = np.cross(t0, rng.normal(size=3))
    u0 /= np.linalg.norm(u0)
    s = np.array([0.0, 30.0, 75.0])
    phi = np.radians(6.0) / 30.0 * s
    pos = (np.sin(phi)[:, None] * t0 + (1 - np.cos(phi))[:, None] * u0) / (np.radians(6.0) / 30)
    assert first_tangent(pos) == pytest.approx(t0, abs=1e-12)
    md, inc, azi = survey_from_positions(pos)
    assert md == pytest.approx(s, abs=1e-9)
    assert inc[0] == pytest.approx(25.0, abs=1e-9) and azi[0] == pytest.approx(140.0, abs=1e-9)


def test_straight_positions_give_a_straight_survey():
    d = unit_tangent(63.0, 301.0)
    pos = np.array([0.0, 10.0, 35.0, 100.0])[:, None] * d
    md, inc, azi = survey_from_positions(pos)
    assert md == pytest.approx([0.0, 10.0, 35.0, 100.0], abs=1e-12)
    assert inc == pytest.approx(63.0, abs=1e-10) and azi == pytest.approx(301.0, abs=1e-10)


def test_agrees_with_welleng_survey_from_positions():
    md, inc, azi = random_well(4, n=200)
    pos, _ = minimum_curvature(md, inc, azi)
    theirs = welleng_inverse(pos, unit_tangent(inc[0], azi[0]), deg=True)
    ours = survey_from_positions(pos, inc[0], azi[0], md0_m=0.0)
    assert ours[0] == pytest.approx(theirs[0], abs=1e-8)
    assert ours[1] == pytest.approx(theirs[1], abs=1e-7)
    assert azimuth_error(ours[2], theirs[2]) < 1e-6


def test_coincident_positions_are_refused():
    pos = np.array([[0.0, 0, 0], [0, 0, 10], [0, 0, 10]])
    with pytest.raises(ValueError, match="position 2"):
        survey_from_positions(pos)
    with pytest.raises(ValueError):
        survey_from_positions(np.zeros((1, 3)))
