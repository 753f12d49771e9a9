import numpy as np
import pytest

from boretrace.earth import EARTH_RATE_DEG_H, Site, earth_rate_ned, normal_gravity


def test_earth_rate_in_degrees_per_hour():
    assert EARTH_RATE_DEG_H == pytest.approx(15.041067, abs=1e-6)


def test_somigliana_reference_values():
    # WGS84 normal gravity at the equator and the pole (NIMA TR8350.2 table 3.4).
    assert normal_gravity(0.0) == pytest.approx(9.7803253359, abs=1e-10)
    assert normal_gravity(90.0) == pytest.approx(9.8321849378, abs=1e-9)


def test_somigliana_matches_the_grs80_series_formula():
    # Independent series form (Moritz 1980): accurate to about 1e-6 m/s^2.
    lat = np.linspace(-90, 90, 37)
    s = np.sin(np.radians(lat))
    series = 9.780327 * (1 + 0.0053024 * s**2 - 0.0000058 * np.sin(np.radians(2 * lat)) ** 2)
    assert np.allclose(normal_gravity(lat), series, atol=3e-6)


def test_height_correction_is_free_air_gradient():
    slope = (normal_gravity(34.0, 100.0) - normal_gravity(34.0, 0.0)) / 100.0
    assert slope == pytest.approx(-3.086e-6, rel=2e-3)


def test_earth_rate_components_and_hemispheres():
    north = earth_rate_ned(34.0)
    south = earth_rate_ned(-34.0)
    assert np.linalg.norm(north) == pytest.approx(EARTH_RATE_DEG_H)
    assert north[2] < 0 < south[2]  # the spin axis points up in the north
    assert north[0] == pytest.approx(south[0])
    assert Site(-34.0).vertical_rate_deg_h == pytest.approx(-Site(34.0).vertical_rate_deg_h)


@pytest.mark.parametrize("lat", [90.0, -90.0, 91.0, float("nan")])
def test_impossible_latitude_is_refused(lat):
    with pytest.raises(ValueError, match="latitude"):
        Site(lat)
