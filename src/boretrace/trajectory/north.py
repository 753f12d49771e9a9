"""True and grid north: the surface location and the meridian convergence, from pyproj.

The meridian convergence γ is the angle from true north to grid north, positive when
grid north lies east (clockwise) of true north; pyproj's
``Proj.get_factors(lon, lat).meridian_convergence`` uses the same sign. Hence

    grid azimuth = true azimuth − γ,

and a local offset (north, east) is turned into grid axes by the rotation −γ. One γ,
at the surface location, serves the whole well; no grid scale factor is applied (the
offsets stay ground lengths). A location must lie within the CRS's published area of
use (with a 1° margin), where its grid north means something.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyproj
from numpy.typing import ArrayLike, NDArray
from pyproj.exceptions import CRSError, ProjError


@dataclass(frozen=True)
class Location:
    """A surface location: geographic, and in a projected CRS's grid where one is known."""

    latitude: float
    longitude: float
    crs: str | None = None
    easting: float | None = None
    northing: float | None = None
    convergence_deg: float | None = None
    scale_factor: float | None = None  # the projection's point scale factor there

    def as_dict(self) -> dict[str, float | None]:
        """The listing meta's ``surface_location`` block."""
        return {
            "latitude": self.latitude,
            "longitude": self.longitude,
            "easting": self.easting,
            "northing": self.northing,
        }


def projected_crs(text: str) -> pyproj.CRS:
    """A projected CRS from ``EPSG:32633``, ``32633`` or any pyproj string; else ValueError."""
    name = text.strip()
    try:
        crs = pyproj.CRS.from_user_input(f"EPSG:{name}" if name.isdigit() else name)
    except CRSError:
        raise ValueError(f"pyproj does not know the CRS {text!r}") from None
    if not crs.is_projected:
        raise ValueError(f"{crs.to_string()} is not a projected CRS: it has no grid north")
    return crs


def meridian_convergence(crs: pyproj.CRS, latitude: float, longitude: float) -> float:
    """γ in degrees at a geographic point: the true azimuth of grid north."""
    factors = pyproj.Proj(crs).get_factors(longitude, latitude, errcheck=True)
    gamma = float(factors.meridian_convergence)
    if not np.isfinite(gamma):
        raise ValueError(f"({latitude:g}, {longitude:g}) is outside {crs.to_string()}")
    return gamma


def from_grid(crs: pyproj.CRS, easting: float, northing: float) -> Location:
    """The location of a grid point: its latitude, longitude and convergence."""
    to_geographic = pyproj.Transformer.from_crs(crs, crs.geodetic_crs, always_xy=True)
    try:
        lon, lat = to_geographic.transform(easting, northing, errcheck=True)
    except ProjError:
        raise ValueError(f"({easting:g}, {northing:g}) is outside {crs.to_string()}") from None
    return _located(crs, float(lat), float(lon), easting, northing)


def from_geographic(crs: pyproj.CRS, latitude: float, longitude: float) -> Location:
    """The location of a geographic point in a CRS: its easting, northing and convergence."""
    to_grid = pyproj.Transformer.from_crs(crs.geodetic_crs, crs, always_xy=True)
    try:
        easting, northing = to_grid.transform(longitude, latitude, errcheck=True)
    except ProjError:
        raise ValueError(f"({latitude:g}, {longitude:g}) is outside {crs.to_string()}") from None
    return _located(crs, latitude, longitude, float(easting), float(northing))


AREA_MARGIN_DEG = 1.0
"""How far outside a CRS's published area of use a location may lie, degrees."""


def _located(
    crs: pyproj.CRS, latitude: float, longitude: float, easting: float, northing: float
) -> Location:
    if not all(np.isfinite([latitude, longitude, easting, northing])):
        raise ValueError(f"the location is outside {crs.to_string()}")
    area = crs.area_of_use
    m = AREA_MARGIN_DEG
    if area is not None and not (
        area.south - m <= latitude <= area.north + m and area.west - m <= longitude <= area.east + m
    ):
        raise ValueError(
            f"({latitude:.6g}, {longitude:.6g}) is outside the area of use of "
            f"{crs.to_string()} (lat {area.south:g} to {area.north:g}, "
            f"lon {area.west:g} to {area.east:g})"
        )
    gamma = meridian_convergence(crs, latitude, longitude)
    factors = pyproj.Proj(crs).get_factors(longitude, latitude, errcheck=True)
    scale = float(factors.meridional_scale)
    return Location(latitude, longitude, crs.to_string(), easting, northing, gamma, scale)


def grid_azimuth(true_azimuth_deg: ArrayLike, convergence_deg: float) -> NDArray:
    """Grid azimuth = true azimuth − γ, in [0, 360)."""
    return np.mod(np.asarray(true_azimuth_deg, dtype=float) - convergence_deg, 360.0)


def to_grid_axes(north_east: ArrayLike, convergence_deg: float) -> NDArray:
    """Offsets (..., 2) from true-north axes to grid-north axes (rotation by −γ)."""
    ne = np.asarray(north_east, dtype=float)
    g = np.radians(convergence_deg)
    c, s = np.cos(g), np.sin(g)
    return np.stack([c * ne[..., 0] + s * ne[..., 1], c * ne[..., 1] - s * ne[..., 0]], axis=-1)
