import numpy as np
import pytest

from boretrace.attitude import (
    angles_from_body,
    body_from_angles,
    closure,
    gyrocompass,
    wrap180,
)
from boretrace.earth import Site


def random_angles(rng, n, inc_lo=0.5):
    return rng.uniform(inc_lo, 179.5, n), rng.uniform(0, 360, n), rng.uniform(0, 360, n)


def test_rotation_is_proper_orthonormal():
    inc, azi, tf = random_angles(np.random.default_rng(0), 200)
    r = body_from_angles(inc, azi, tf)
    assert np.allclose(r @ np.swapaxes(r, -1, -2), np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(r), 1.0)


def test_iscwsa_gravity_components():
    g = 9.8
    inc, azi, tf = random_angles(np.random.default_rng(1), 100)
    gb = body_from_angles(inc, azi, tf) @ np.array([0, 0, g])
    i, t = np.radians(inc), np.radians(tf)
    assert np.allclose(gb[:, 0], -g * np.sin(i) * np.sin(t))
    assert np.allclose(gb[:, 1], -g * np.sin(i) * np.cos(t))
    assert np.allclose(gb[:, 2], g * np.cos(i))


def test_toolface_zero_puts_y_on_high_side_and_grows_clockwise():
    # Deviated hole heading north: high side is up-and-north, right side is east.
    r0 = body_from_angles(60.0, 0.0, 0.0)
    high = np.array([np.cos(np.radians(60)), 0.0, -np.sin(np.radians(60))])
    assert np.allclose(r0[1], high)
    r90 = body_from_angles(60.0, 0.0, 90.0)
    assert np.allclose(r90[1], [0, 1, 0])  # Y turned clockwise (looking down-hole) to the right
    assert np.allclose(r90[0], high)


def test_round_trip_over_random_attitudes():
    inc, azi, tf = random_angles(np.random.default_rng(2), 1000)
    out = angles_from_body(body_from_angles(inc, azi, tf))
    assert np.allclose(out["inc_deg"], inc, atol=1e-9)
    assert np.allclose(wrap180(out["azi_deg"] - azi), 0, atol=1e-9)
    assert np.allclose(wrap180(out["gtf_deg"] - tf), 0, atol=1e-9)


def test_gyro_toolface_is_azimuth_plus_toolface_when_vertical():
    out = angles_from_body(body_from_angles(0.0, 40.0, 30.0))
    assert out["gyro_tf_deg"] == pytest.approx(70.0)


@pytest.mark.parametrize("lat", [-70.0, -34.0, 0.0, 34.0, 70.0])
def test_gyrocompass_recovers_attitude_from_exact_vectors(lat):
    site = Site(lat)
    inc, azi, tf = random_angles(np.random.default_rng(3), 300)
    r = body_from_angles(inc, azi, tf)
    f, w = r @ site.specific_force_ned(), r @ site.earth_rate_ned()
    assert np.allclose(gyrocompass(f, w), r, atol=1e-12)
    c = closure(f, w)
    assert np.allclose(c["earth_rate_v_deg_h"], site.vertical_rate_deg_h)
    assert np.allclose(c["earth_rate_h_deg_h"], site.horizontal_rate_deg_h)
    assert np.allclose(c["g_total_ms2"], site.gravity_ms2)
