"""The five calculation methods against analytic truth: straight holes, circular arcs in a
vertical and in an inclined plane, a helix and the radius-of-curvature model curve, where
each method's result or error can be written down independently of the code."""

import numpy as np
import pytest
from scipy.integrate import quad

from boretrace.trajectory.methods import METHODS, positions, wrap_180
from boretrace.trajectory.mincurve import dogleg, minimum_curvature, ratio_factor, unit_tangent


def angles_of(t):
    """Inclination and azimuth (deg) of unit tangents (n, 3), written out independently."""
    inc = np.degrees(np.arctan2(np.hypot(t[:, 0], t[:, 1]), t[:, 2]))
    return inc, np.degrees(np.arctan2(t[:, 1], t[:, 0])) % 360.0


@pytest.mark.parametrize("method", list(METHODS))
def test_straight_hole_is_exact_for_every_method(method):
    rng = np.random.default_rng(4)
    for _ in range(5):
        inc, azi = rng.uniform(0, 180), rng.uniform(0, 360)
        md = np.sort(rng.uniform(0, 3000, 12))
        tie = rng.normal(0, 100, 3)
        pos = positions(md, np.full(12, inc), np.full(12, azi), method, tie)
        d = np.array(
            [
                np.sin(np.radians(inc)) * np.cos(np.radians(azi)),
                np.sin(np.radians(inc)) * np.sin(np.radians(azi)),
                np.cos(np.radians(inc)),
            ]
        )
        assert pos == pytest.approx(tie + (md - md[0])[:, None] * d, abs=1e-9)


def vertical_arc(i0_deg=10.0, kappa_deg_30m=6.0, azi=57.0, n=25, length=30.0):
    """Constant build in a vertical plane: stations and exact positions."""
    kappa = np.radians(kappa_deg_30m) / 30.0
    md = np.arange(n) * length
    inc = i0_deg + np.degrees(kappa * md)
    i0, i = np.radians(i0_deg), np.radians(inc)
    h = (np.cos(i0) - np.cos(i)) / kappa
    a = np.radians(azi)
    truth = np.stack([h * np.cos(a), h * np.sin(a), (np.sin(i) - np.sin(i0)) / kappa], axis=1)
    return md, inc, np.full(n, azi), truth, kappa


def test_vertical_arc_exact_for_minimum_curvature_and_radius_of_curvature():
    md, inc, azi, truth, _ = vertical_arc()
    for method in ("minimum-curvature", "radius-of-curvature"):
        assert positions(md, inc, azi, method) == pytest.approx(truth, abs=1e-9)


def test_vertical_arc_known_errors_of_the_other_methods():
    md, inc, azi, truth, kappa = vertical_arc(kappa_deg_30m=15.0, n=11)
    exact = np.diff(truth, axis=0)
    beta = kappa * np.diff(md)  # the dogleg of each interval
    # balanced tangential = exact chord / RF;  RF = tan(β/2)/(β/2)
    bt = np.diff(positions(md, inc, azi, "balanced-tangential"), axis=0)
    assert bt == pytest.approx(exact * (beta / 2 / np.tan(beta / 2))[:, None], abs=1e-9)
    # average angle: ΔMD along the mid tangent, the chord is ΔMD·sinc(β/2) along it
    aa = np.diff(positions(md, inc, azi, "average-angle"), axis=0)
    assert aa == pytest.approx(exact / np.sinc(beta / 2 / np.pi)[:, None], abs=1e-9)
    # tangential: ΔTVD = ΔMD cos I2 against (sin I2 − sin I1)/κ
    tan = np.diff(positions(md, inc, azi, "tangential"), axis=0)
    i = np.radians(inc)
    assert tan[:, 2] - exact[:, 2] == pytest.approx(
        np.diff(md) * np.cos(i[1:]) - np.diff(np.sin(i)) / kappa, abs=1e-9
    )
    assert np.all(tan[:, 2] < exact[:, 2])  # building (to 160°): cos I2 < mean cos I


def inclined_circle(n=40, kappa_deg_30m=8.0, step=30.0, seed=3):
    """A circle in a random plane: t(s) = cos κs t0 + sin κs u0."""
    kappa = np.radians(kappa_deg_30m) / 30.0
    rng = np.random.default_rng(seed)
    t0 = np.array([0.3, -0.2, 0.9])
    t0 /= np.linalg.norm(t0)
    u0 = np.cross(t0, rng.normal(size=3))
    u0 /= np.linalg.norm(u0)
    s = np.arange(n) * step
    phi = kappa * s
    t = np.cos(phi)[:, None] * t0 + np.sin(phi)[:, None] * u0
    p = (np.sin(phi)[:, None] * t0 + (1 - np.cos(phi))[:, None] * u0) / kappa
    inc, azi = angles_of(t)
    return s, inc, azi, p, kappa


def test_inclined_circle_exact_for_minimum_curvature_and_balanced_tangential_error():
    md, inc, azi, truth, kappa = inclined_circle()
    assert positions(md, inc, azi) == pytest.approx(truth, abs=1e-9)
    _, beta = minimum_curvature(md, inc, azi)
    assert beta == pytest.approx(kappa * np.diff(md), abs=1e-12)
    bt = np.diff(positions(md, inc, azi, "balanced-tangential"), axis=0)
    rf = np.tan(beta / 2) / (beta / 2)
    assert bt * rf[:, None] == pytest.approx(np.diff(truth, axis=0), abs=1e-9)


def helix(n, length, inc_deg=55.0, turn_deg_30m=5.0, a0=80.0):
    """Constant inclination, constant turn: a helix about the vertical."""
    tau = np.radians(turn_deg_30m) / 30.0
    md = np.linspace(0.0, length, n)
    azi = a0 + np.degrees(tau * md)
    i, a, a0r = np.radians(inc_deg), np.radians(azi), np.radians(a0)
    r = np.sin(i) / tau
    truth = np.stack(
        [r * (np.sin(a) - np.sin(a0r)), r * (np.cos(a0r) - np.cos(a)), md * np.cos(i)], axis=1
    )
    return md, np.full(n, inc_deg), azi % 360.0, truth


def test_helix_exact_for_radius_of_curvature_and_known_for_average_angle():
    md, inc, azi, truth = helix(31, 900.0)
    assert positions(md, inc, azi, "radius-of-curvature") == pytest.approx(truth, abs=1e-9)
    aa = np.diff(positions(md, inc, azi, "average-angle"), axis=0)
    exact = np.diff(truth, axis=0)
    half = np.radians(wrap_180(np.diff(azi))) / 2
    assert aa[:, :2] * np.sinc(half / np.pi)[:, None] == pytest.approx(exact[:, :2], abs=1e-9)
    assert aa[:, 2] == pytest.approx(exact[:, 2], abs=1e-9)


def test_minimum_curvature_on_a_helix_converges_at_second_order():
    errors = []
    for n in (31, 61, 121):
        md, inc, azi, truth = helix(n, 900.0, turn_deg_30m=10.0)
        errors.append(np.abs(positions(md, inc, azi)[-1] - truth[-1]).max())
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert errors[0] > 1e-3  # the helix is not made of circular arcs
    assert ratios == pytest.approx(4.0, rel=0.05)


def test_radius_of_curvature_model_curve_against_quadrature():
    """Inclination linear in MD and azimuth linear in horizontal length, integrated numerically."""
    i1, i2, a1, a2 = np.radians([20.0, 47.0, 300.0, 340.0])
    length = 120.0
    k = (i2 - i1) / length
    h_total = (np.cos(i1) - np.cos(i2)) / k

    def inc(s):
        return i1 + k * s

    def azi(s):
        return a1 + (a2 - a1) * (np.cos(i1) - np.cos(inc(s))) / k / h_total

    north = quad(lambda s: np.sin(inc(s)) * np.cos(azi(s)), 0, length, epsabs=1e-13)[0]
    east = quad(lambda s: np.sin(inc(s)) * np.sin(azi(s)), 0, length, epsabs=1e-13)[0]
    down = quad(lambda s: np.cos(inc(s)), 0, length, epsabs=1e-13)[0]
    pos = positions([0, length], np.degrees([i1, i2]), np.degrees([a1, a2]), "radius-of-curvature")
    assert pos[1] == pytest.approx([north, east, down], abs=1e-9)


@pytest.mark.parametrize("method", list(METHODS))
def test_turning_through_north_is_the_short_way(method):
    md = np.array([0.0, 30.0, 60.0])
    inc = np.array([30.0, 32.0, 34.0])
    a = positions(md, inc, np.array([350.0, 5.0, 20.0]), method)
    b = positions(md, inc, np.array([170.0, 185.0, 200.0]), method)
    # the same well turned by 180° about the vertical
    assert a[:, :2] == pytest.approx(-b[:, :2], abs=1e-9)
    assert a[:, 2] == pytest.approx(b[:, 2], abs=1e-9)


def test_dogleg_is_stable_for_tiny_and_near_180_degree_angles():
    t1 = unit_tangent(40.0, 10.0)
    for beta in (1e-12, 1e-8, 1e-4, 1.0, np.pi - 1e-6):
        axis = np.cross(t1, [0.0, 0.0, 1.0])
        axis /= np.linalg.norm(axis)
        t2 = np.cos(beta) * t1 + np.sin(beta) * np.cross(axis, t1)
        assert dogleg(t1, t2) == pytest.approx(beta, rel=1e-9)
    assert ratio_factor(np.array([0.0, 1e-6, 0.5])) == pytest.approx(
        [1.0, 1.0, np.tan(0.25) / 0.25], rel=1e-15
    )


def test_unknown_method_is_a_key_error():
    with pytest.raises(KeyError):
        positions([0, 1], [0, 0], [0, 0], "cubic")
