"""True ↔ grid north: the meridian convergence and its sign, against pyproj's own factors
and against geodesics computed independently (pyproj.Geod) from projected points."""

import numpy as np
import pytest
from pyproj import CRS, Proj, Transformer

from boretrace.trajectory import north
from boretrace.trajectory.methods import wrap_180

PLACES = [  # (crs, latitude, longitude)
    ("EPSG:32633", 60.0, 17.0),  # east of the central meridian, north: γ > 0
    ("EPSG:32633", 60.0, 13.0),  # west: γ < 0
    ("EPSG:32733", -35.0, 17.5),  # southern hemisphere, east: γ < 0
    ("EPSG:27700", 57.0, -5.0),  # British National Grid
    ("EPSG:2056", 46.5, 9.8),  # Swiss LV95 (oblique Mercator)
]


def grid_north_true_azimuth(crs, lat, lon, step=1.0):
    """True azimuth of a short step along grid north, from a geodesic on the CRS's ellipsoid."""
    to_grid = Transformer.from_crs(CRS(crs).geodetic_crs, CRS(crs), always_xy=True)
    to_geo = Transformer.from_crs(CRS(crs), CRS(crs).geodetic_crs, always_xy=True)
    e, n = to_grid.transform(lon, lat)
    lon2, lat2 = to_geo.transform(e, n + step)
    return CRS(crs).get_geod().inv(lon, lat, lon2, lat2)[0]


@pytest.mark.parametrize(("crs", "lat", "lon"), PLACES)
def test_convergence_matches_pyproj_factors_and_geodesics(crs, lat, lon):
    gamma = north.meridian_convergence(north.projected_crs(crs), lat, lon)
    assert gamma == pytest.approx(Proj(crs).get_factors(lon, lat).meridian_convergence, abs=1e-12)
    assert gamma == pytest.approx(grid_north_true_azimuth(crs, lat, lon), abs=1e-5)


def test_sign_convention_east_of_the_central_meridian():
    crs = north.projected_crs("EPSG:32633")  # central meridian 15°E
    assert north.meridian_convergence(crs, 60.0, 17.0) > 0  # grid north east of true north
    assert north.meridian_convergence(crs, 60.0, 13.0) < 0
    assert north.meridian_convergence(crs, 60.0, 15.0) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize(("crs", "lat", "lon"), PLACES)
def test_a_line_along_grid_north_has_grid_azimuth_zero(crs, lat, lon):
    gamma = north.meridian_convergence(north.projected_crs(crs), lat, lon)
    true_azimuth = grid_north_true_azimuth(crs, lat, lon)
    assert wrap_180(north.grid_azimuth(true_azimuth, gamma)) == pytest.approx(0, abs=1e-5)
    # a 100 m offset along it is (100, 0) in grid axes
    a = np.radians(true_azimuth)
    ne = north.to_grid_axes(np.array([100 * np.cos(a), 100 * np.sin(a)]), gamma)
    assert ne == pytest.approx([100.0, 0.0], abs=1e-4)


def test_grid_point_and_geographic_point_agree():
    crs = north.projected_crs("32633")
    here = north.from_geographic(crs, 61.25, 16.5)
    back = north.from_grid(crs, here.easting, here.northing)
    assert (back.latitude, back.longitude) == pytest.approx((61.25, 16.5), abs=1e-9)
    assert back.convergence_deg == pytest.approx(here.convergence_deg, abs=1e-9)
    assert here.crs == "EPSG:32633"


@pytest.mark.parametrize("text", ["EPSG:99999", "not a crs", "EPSG:4326"])
def test_unknown_or_geographic_crs_is_refused(text):
    with pytest.raises(ValueError):
        north.projected_crs(text)


def test_location_outside_the_crs_is_refused():
    crs = north.projected_crs("EPSG:32633")
    with pytest.raises(ValueError, match="area of use"):
        north.from_geographic(crs, 60.0, 100.0)
    with pytest.raises(ValueError):
        north.from_grid(crs, 1e12, 1e12)
