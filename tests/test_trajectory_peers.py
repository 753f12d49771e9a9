"""Every method and the interpolation against the peers welleng and wellpathpy, used as
black boxes on the same random wells."""

import numpy as np
import pytest
import wellpathpy as wp
from welleng.utils import MinCurve

from boretrace.trajectory.interpolate import arcs, at_md, at_tvd
from boretrace.trajectory.listing import rates
from boretrace.trajectory.methods import positions


def random_well(seed, n=400, wrap=True):
    """A random well; without ``wrap`` its azimuth stays within 20–340° (no turn
    through north) and every interval changes both angles (wellpathpy needs both)."""
    rng = np.random.default_rng(seed)
    md = np.concatenate([[0.0], np.cumsum(rng.uniform(3, 90, n - 1))])
    inc = np.clip(np.abs(np.cumsum(rng.normal(0, 4, n))) + 0.1, 0.1, 179)
    azi = np.cumsum(rng.normal(0, 8, n))
    azi = azi % 360 if wrap else 20 + np.abs((azi % 640) - 320)
    return md, inc, azi


@pytest.mark.parametrize("seed", range(5))
def test_minimum_curvature_agrees_with_welleng_and_wellpathpy(seed):
    md, inc, azi = random_well(seed)
    ours = positions(md, inc, azi)
    theirs = MinCurve(md, np.radians(inc), np.radians(azi), frame="nev").poss
    assert ours == pytest.approx(theirs, abs=1e-9)
    tvd, n, e, dls = wp.mincurve.minimum_curvature(md, inc, azi)
    assert ours == pytest.approx(np.column_stack([n, e, tvd]), abs=1e-9)
    assert rates(md, inc, azi, 30.0)[0] == pytest.approx(dls, abs=1e-9)


@pytest.mark.parametrize(
    ("method", "choice"),
    [("balanced-tangential", "bal"), ("average-angle", "avg"), ("tangential", "high")],
)
def test_tangential_family_agrees_with_wellpathpy(method, choice):
    md, inc, azi = random_well(7, wrap=False)
    tvd, n, e = wp.tan.tan_method(md, inc, azi, choice=choice)
    assert positions(md, inc, azi, method) == pytest.approx(np.column_stack([n, e, tvd]), abs=1e-8)


def test_radius_of_curvature_agrees_with_wellpathpy():
    md, inc, azi = random_well(8, wrap=False)
    tvd, n, e = wp.rad_curv.radius_curvature(md, inc, azi)
    ours = positions(md, inc, azi, "radius-of-curvature")
    # wellpathpy divides (cos I1 − cos I2) by ΔI directly: a few ulp of cancellation
    assert ours == pytest.approx(np.column_stack([n, e, tvd]), abs=1e-7)


def test_interpolation_agrees_with_welleng_and_wellpathpy():
    md, inc, azi = random_well(9, n=150)
    q = np.random.default_rng(10).uniform(0, md[-1], 2000)
    pos, qi, qa = at_md(arcs(md, inc, azi), q)
    mc = MinCurve(md, np.radians(inc), np.radians(azi), frame="nev")
    wpos, winc, wazi = mc.interpolate(q, angles=True)
    assert pos == pytest.approx(wpos, abs=1e-9)
    assert qi == pytest.approx(np.degrees(winc), abs=1e-9)
    assert np.abs((qa - np.degrees(wazi) + 180) % 360 - 180).max() < 1e-8
    qs = np.sort(q)
    dev = wp.deviation(md, inc, azi).minimum_curvature().resample(qs)
    assert at_md(arcs(md, inc, azi), qs)[0] == pytest.approx(
        np.column_stack([dev.northing, dev.easting, dev.depth]), abs=1e-6
    )


def test_tvd_crossings_agree_with_welleng():
    md, inc, azi = random_well(11, n=120)
    inc = 90 + 30 * np.sin(md / 400.0)  # an undulating, near-horizontal well
    a = arcs(md, inc, azi)
    mc = MinCurve(md, np.radians(inc), np.radians(azi), frame="nev")
    tvd = a.pos[:, 2]
    for target in np.linspace(tvd.min() + 1, tvd.max() - 1, 7):
        ours = at_tvd(a, target)
        assert len(ours) >= 1
        assert ours == pytest.approx(mc.interpolate_tvd(target), abs=1e-6)
