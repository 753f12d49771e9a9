"""Earth constants and the site model: earth rate and WGS84 normal gravity.

All functions take angles in degrees (the interface unit) and return SI values,
except where a name says otherwise. Rates in ``deg/h`` equal arcseconds per
second, the unit the gyro model of the paper works in.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

EARTH_RATE_RAD_S = 7.292115e-5
"""Sidereal rotation rate of the earth, rad/s (WGS84)."""

EARTH_RATE_DEG_H = float(np.degrees(EARTH_RATE_RAD_S) * 3600.0)
"""The same in deg/h (15.041067), equal to arcsec/s."""

STANDARD_GRAVITY = 9.80665
"""The unit ``g`` used in g-sensitivity coefficients (deg/h per g), m/s²."""

# WGS84 ellipsoid and Somigliana normal-gravity constants.
WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_GM_RATIO_M = 0.00344978650684  # m = ω²a²b/GM
_GAMMA_E = 9.7803253359
_K_SOMIGLIANA = 0.00193185265241
_E2 = 0.00669437999013


def normal_gravity(latitude_deg: ArrayLike, height_m: ArrayLike = 0.0) -> NDArray[np.float64]:
    """WGS84 normal gravity (Somigliana) with the second-order height correction, m/s².

    γ(φ) = γe (1 + k sin²φ) / sqrt(1 − e² sin²φ), then
    γ(φ, h) = γ(φ) [1 − 2/a (1 + f + m − 2 f sin²φ) h + 3 h² / a²].
    """
    s2 = np.sin(np.radians(np.asarray(latitude_deg, dtype=float))) ** 2
    h = np.asarray(height_m, dtype=float)
    gamma = _GAMMA_E * (1.0 + _K_SOMIGLIANA * s2) / np.sqrt(1.0 - _E2 * s2)
    corr = 1.0 - 2.0 / WGS84_A * (1.0 + WGS84_F + WGS84_GM_RATIO_M - 2.0 * WGS84_F * s2) * h
    return gamma * (corr + 3.0 * h**2 / WGS84_A**2)


def earth_rate_ned(latitude_deg: ArrayLike) -> NDArray[np.float64]:
    """Earth-rate vector in the local NED frame, deg/h: ωe (cos L, 0, −sin L)."""
    lat = np.radians(np.asarray(latitude_deg, dtype=float))
    zero = np.zeros_like(lat)
    return EARTH_RATE_DEG_H * np.stack([np.cos(lat), zero, -np.sin(lat)], axis=-1)


def specific_force_ned(gravity_ms2: ArrayLike) -> NDArray[np.float64]:
    """Specific force sensed at rest in NED, m/s²: (0, 0, −g), i.e. pointing up."""
    g = np.asarray(gravity_ms2, dtype=float)
    zero = np.zeros_like(g)
    return np.stack([zero, zero, -g], axis=-1)


def check_latitude(latitude_deg: float) -> None:
    """Raise ``ValueError`` unless −90 < latitude < 90 (gyrocompassing needs cos L > 0)."""
    if not np.isfinite(latitude_deg) or abs(latitude_deg) >= 90.0:
        raise ValueError(f"latitude {latitude_deg!r} deg is impossible: it must lie in (-90, 90)")


class Site:
    """Where a calibration or survey happens: latitude, height and the gravity used.

    ``gravity_ms2`` defaults to WGS84 normal gravity at the site; pass a measured
    value to override it. ``earth_rate_deg_h`` exists for earth-rate-free test data.
    """

    def __init__(
        self,
        latitude_deg: float,
        height_m: float = 0.0,
        gravity_ms2: float | None = None,
        earth_rate_deg_h: float = EARTH_RATE_DEG_H,
    ) -> None:
        check_latitude(latitude_deg)
        if not np.isfinite(height_m) or not -12000.0 < height_m < 12000.0:
            raise ValueError(
                f"height {height_m!r} m is implausible: it must lie in (-12000, 12000)"
            )
        if gravity_ms2 is not None and not 9.7 < gravity_ms2 < 9.9:
            raise ValueError(f"gravity {gravity_ms2!r} m/s^2 is implausible: expected 9.7 to 9.9")
        self.latitude_deg = float(latitude_deg)
        self.height_m = float(height_m)
        self.gravity_measured = gravity_ms2 is not None
        self.gravity_ms2 = float(
            normal_gravity(latitude_deg, height_m) if gravity_ms2 is None else gravity_ms2
        )
        self.earth_rate_deg_h = float(earth_rate_deg_h)

    @property
    def horizontal_rate_deg_h(self) -> float:
        """ωe·cos L, deg/h: the part of the earth rate that points north."""
        return self.earth_rate_deg_h * float(np.cos(np.radians(self.latitude_deg)))

    @property
    def vertical_rate_deg_h(self) -> float:
        """ωe·sin L, deg/h, positive up (northern hemisphere)."""
        return self.earth_rate_deg_h * float(np.sin(np.radians(self.latitude_deg)))

    def earth_rate_ned(self) -> NDArray[np.float64]:
        """Earth-rate vector in NED, deg/h."""
        return self.earth_rate_deg_h / EARTH_RATE_DEG_H * earth_rate_ned(self.latitude_deg)

    def specific_force_ned(self) -> NDArray[np.float64]:
        """Specific force at rest in NED, m/s²."""
        return specific_force_ned(self.gravity_ms2)

    def to_dict(self) -> dict[str, float | bool]:
        return {
            "latitude_deg": self.latitude_deg,
            "height_m": self.height_m,
            "gravity_ms2": self.gravity_ms2,
            "gravity_source": "measured" if self.gravity_measured else "WGS84 normal gravity",
            "earth_rate_deg_h": self.earth_rate_deg_h,
        }
