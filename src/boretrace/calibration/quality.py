"""Calibration diagnostics and their pass/warn/fail rules.

The closures apply the finished calibration to every one of the 24 points: a good
calibration turns each back into |f| = g and |ω| = ωe, split into ωe·sin L up and
ωe·cos L horizontal. The same closure function checks survey stations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..attitude import closure
from ..checks import Check, Limit, check
from ..earth import STANDARD_GRAVITY, Site
from ..sensors import SensorModel
from ..tables import POSITIONS
from .data import RotationData, SixPositionData
from .fit import FitResult
from .paper import TURN_ARCSEC

ARCSEC_PER_RAD = 180.0 / np.pi * 3600.0

LIMITS = {
    "accel_residual": Limit(
        "accel_residual", 10.0, 50.0, "ug", "sd of accelerometer fit residuals within a position"
    ),
    "gyro_residual": Limit(
        "gyro_residual", 0.1, 0.5, "deg/h", "sd of gyro fit residuals within a position"
    ),
    "gravity_closure": Limit(
        "gravity_closure", 50.0, 200.0, "ug", "calibrated |f| minus the site gravity, per point"
    ),
    "earth_rate_closure": Limit(
        "earth_rate_closure", 0.1, 0.5, "deg/h", "calibrated |w| minus the earth rate, per point"
    ),
    "earth_rate_h_closure": Limit(
        "earth_rate_h_closure",
        0.1,
        0.5,
        "deg/h",
        "fitted horizontal earth rate minus we*cos(L), per position",
    ),
    "levelling": Limit(
        "levelling", 6.0, 30.0, "arcmin", "turntable axis tilt from the vertical, per position"
    ),
    "accel_misalignment": Limit(
        "accel_misalignment",
        1800.0,
        7200.0,
        "arcsec",
        "accelerometer axis from its nominal body axis",
    ),
    "gyro_misalignment": Limit(
        "gyro_misalignment", 1800.0, 7200.0, "arcsec", "gyro axis from its nominal body axis"
    ),
    "accel_asymmetry": Limit(
        "accel_asymmetry",
        100.0,
        1000.0,
        "ppm",
        "accelerometer +g/-g scale asymmetry (with any 2nd-order term)",
    ),
    "gyro_asymmetry": Limit(
        "gyro_asymmetry", 50.0, 500.0, "ppm", "gyro scale asymmetry between + and - turns"
    ),
}


@dataclass(frozen=True)
class Diagnostics:
    """Everything the report shows beyond the coefficients."""

    gravity_closure_ug: NDArray  # (6, 4)
    earth_rate_closure_deg_h: NDArray  # (6, 4)
    earth_rate_v_deg_h: NDArray  # (6, 4)
    earth_rate_h_deg_h: NDArray  # (6, 4)
    horizontal_rate_deg_h: NDArray  # (6,) from the fit
    levelling_arcmin: NDArray  # (6,)
    accel_residual_sd_ug: NDArray  # (6, 3)
    gyro_residual_sd_deg_h: NDArray  # (6, 3)
    accel_misalignment_arcsec: NDArray  # (3, 3): row = sensor, column = toward body axis
    gyro_misalignment_arcsec: NDArray
    accel_asymmetry_ppm: NDArray  # (3,)
    gyro_asymmetry_ppm: NDArray  # (3,)
    checks: tuple[Check, ...]


def misalignment_arcsec(scale: NDArray) -> NDArray:
    """Angles of each sensor axis (row) toward each body axis, arcsec; diagonal: total angle
    from the nominal axis."""
    unit = scale / np.linalg.norm(scale, axis=1, keepdims=True)
    angles = np.arcsin(np.clip(unit, -1.0, 1.0)) * ARCSEC_PER_RAD
    diag = np.arccos(np.clip(np.abs(np.diag(unit)), -1.0, 1.0)) * ARCSEC_PER_RAD
    angles[np.diag_indices(3)] = diag
    return angles


def accel_asymmetry_ppm(six: SixPositionData) -> NDArray:
    """(K+ − K−)/K for each accelerometer, with the bias from the four positions where the
    axis lies horizontal (their cross-axis terms cancel in pairs)."""
    f = six.accel.mean(axis=1)  # (6, 3)
    out = np.zeros(3)
    for j in range(3):
        horizontal = [p for p in range(6) if six.up_axis[p] != j]
        bias = f[horizontal, j].mean()
        k_plus, k_minus = f[j, j] - bias, bias - f[j + 3, j]
        out[j] = (k_plus - k_minus) / (0.5 * (k_plus + k_minus)) * 1e6
    return out


def gyro_asymmetry_ppm(six: SixPositionData, rot: RotationData) -> NDArray:
    """(K+ − K−)/K for each gyro about its own axis, with the static rate of the turn taken
    from the same position's four headings (the horizontal earth rate cancels in both)."""
    out = np.zeros(3)
    for i in range(3):
        rate = six.gyro[i, :, i].mean()  # position with axis i up
        rows = rot.axis == i
        plus = rows & (rot.sign > 0)
        minus = rows & (rot.sign < 0)
        k_plus = np.mean(rot.pulses[plus, i] - rate * rot.duration_s[plus]) / TURN_ARCSEC
        k_minus = np.mean(rate * rot.duration_s[minus] - rot.pulses[minus, i]) / TURN_ARCSEC
        out[i] = (k_plus - k_minus) / (0.5 * (k_plus + k_minus)) * 1e6
    return out


def diagnose(
    six: SixPositionData, rot: RotationData, site: Site, model: SensorModel, result: FitResult
) -> Diagnostics:
    """Closures, residual spreads, set-up estimates and the verdict of every rule."""
    force = model.specific_force(six.accel)
    rate = model.angular_rate(six.gyro, force)
    c = closure(force, rate)
    g_ug = (c["g_total_ms2"] - site.gravity_ms2) / STANDARD_GRAVITY * 1e6
    w_total = c["earth_rate_total_deg_h"] - site.earth_rate_deg_h
    h_fit = np.linalg.norm(result.horizontal_rate_at_zero, axis=1)
    f0 = result.force_at_zero
    axial = np.abs(f0[np.arange(6), six.up_axis])
    level = np.degrees(np.arccos(np.clip(axial / np.linalg.norm(f0, axis=1), -1, 1))) * 60.0
    acc_sd = result.accel_residual_ug.std(axis=1, ddof=1)
    gyro_sd = result.gyro_residual_deg_h.std(axis=1, ddof=1)
    acc_mis = misalignment_arcsec(model.accel_scale)
    gyro_mis = misalignment_arcsec(model.gyro_scale)
    acc_asym = accel_asymmetry_ppm(six)
    gyro_asym = gyro_asymmetry_ppm(six, rot)

    points = [
        f"{p} heading {h:g}" for p, hs in zip(POSITIONS, six.heading_deg, strict=True) for h in hs
    ]
    per_pos_sensor = [f"{p} {s}" for p in POSITIONS for s in ("1", "2", "3")]
    sensors = ["axis 1", "axis 2", "axis 3"]
    checks = (
        check(acc_sd, LIMITS["accel_residual"], [f"{x} accelerometer" for x in per_pos_sensor]),
        check(gyro_sd, LIMITS["gyro_residual"], [f"{x} gyro" for x in per_pos_sensor]),
        check(g_ug, LIMITS["gravity_closure"], points),
        check(w_total, LIMITS["earth_rate_closure"], points),
        check(h_fit - site.horizontal_rate_deg_h, LIMITS["earth_rate_h_closure"], list(POSITIONS)),
        check(level, LIMITS["levelling"], list(POSITIONS)),
        check(np.diag(acc_mis), LIMITS["accel_misalignment"], sensors),
        check(np.diag(gyro_mis), LIMITS["gyro_misalignment"], sensors),
        check(acc_asym, LIMITS["accel_asymmetry"], sensors),
        check(gyro_asym, LIMITS["gyro_asymmetry"], sensors),
    )
    return Diagnostics(
        gravity_closure_ug=g_ug,
        earth_rate_closure_deg_h=w_total,
        earth_rate_v_deg_h=c["earth_rate_v_deg_h"],
        earth_rate_h_deg_h=c["earth_rate_h_deg_h"],
        horizontal_rate_deg_h=h_fit,
        levelling_arcmin=level,
        accel_residual_sd_ug=acc_sd,
        gyro_residual_sd_deg_h=gyro_sd,
        accel_misalignment_arcsec=acc_mis,
        gyro_misalignment_arcsec=gyro_mis,
        accel_asymmetry_ppm=acc_asym,
        gyro_asymmetry_ppm=gyro_asym,
        checks=checks,
    )
