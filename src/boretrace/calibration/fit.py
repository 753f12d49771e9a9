"""Weighted least-squares fit of the sensor model over all 24 points.

Unlike the closed form, the fit models what the averaging only cancels: in each
position the turntable's levelling tilt leaves a transverse specific force, and the
unknown north offset a horizontal earth rate, both of which turn with the heading.
Each point is weighted by its duration (white noise). The fit therefore

* yields residuals that are sensor noise, not earth rate,
* removes the levelling error's leak of horizontal earth rate into the up axis,
  which the closed form takes into its g-sensitivities,
* handles unequal turn durations in the rotation table,
* returns a covariance for every coefficient and noise densities for the survey.

Steps: gyro scale from the rotation table; accelerometers and per-position
transverse specific force by alternating linear least squares (they are bilinear);
then one linear fit of gyro bias, g-sensitivity and per-position horizontal earth
rate. The heading sense of the turntable (clockwise or counter-clockwise from
above) is taken from whichever fits the gyros better.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..earth import STANDARD_GRAVITY, Site
from ..sensors import SensorModel
from .data import RotationData, SixPositionData
from .paper import TURN_ARCSEC

MAX_ITERATIONS = 100


@dataclass(frozen=True)
class FitResult:
    """The fitted model, its 1σ uncertainties and what the fit learnt about the set-up."""

    model: SensorModel
    sigma: dict[str, NDArray]  # 1σ of each coefficient, same keys and shapes as cal.json
    heading_sense: int  # +1: heading grows clockwise seen from above
    force_at_zero: NDArray  # (6, 3) body specific force at heading 0, m/s²
    horizontal_rate_at_zero: NDArray  # (6, 3) body horizontal earth rate at heading 0, deg/h
    accel_residual_ug: NDArray  # (6, 4, 3)
    gyro_residual_deg_h: NDArray  # (6, 4, 3)
    accel_density_ms2_rts: NDArray  # (3,)
    gyro_density_deg_h_rts: NDArray  # (3,)
    iterations: int


def _rotation(axis: NDArray, angle_rad: NDArray) -> NDArray:
    """Rodrigues rotation matrices about unit ``axis`` (..., 3) by ``angle_rad`` (...)."""
    k = np.zeros((*axis.shape[:-1], 3, 3))
    k[..., 0, 1], k[..., 0, 2], k[..., 1, 2] = -axis[..., 2], axis[..., 1], -axis[..., 0]
    k = k - np.swapaxes(k, -1, -2)
    s, c = np.sin(angle_rad)[..., None, None], np.cos(angle_rad)[..., None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def heading_rotations(six: SixPositionData, sense: int) -> NDArray:
    """(6, 4, 3, 3): how a NED-fixed vector seen in the body turns from heading 0 to each
    point's heading — about the up axis by ``sense`` × heading, right-handed."""
    up = np.zeros((6, 3))
    up[np.arange(6), six.up_axis] = six.up_sign
    axes = np.broadcast_to(up[:, None, :], (6, 4, 3))
    return _rotation(axes, sense * np.radians(six.heading_deg))


def _wls(design: NDArray, y: NDArray, w: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Weighted least squares: (coefficients, unscaled covariance, residuals)."""
    root = np.sqrt(w)
    coef, *_ = np.linalg.lstsq(design * root[:, None], y * root, rcond=None)
    normal = design.T @ (design * w[:, None])
    return coef, np.linalg.pinv(normal), y - design @ coef


def _transverse_basis(six: SixPositionData) -> NDArray:
    """(6, 3, 2): the two body axes across the up axis of each position."""
    basis = np.zeros((6, 3, 2))
    for p, k in enumerate(six.up_axis):
        basis[p, (k + 1) % 3, 0] = 1.0
        basis[p, (k + 2) % 3, 1] = 1.0
    return basis


def fit_rotation(rot: RotationData) -> tuple[NDArray, NDArray]:
    """Gyro scale from the turns, allowing unequal durations.

    Total pulses of a turn: N = ρ·T ± 360°·3600·K_(i,k), with ρ the rate from bias,
    drift and the earth's axial rate. Returns (scale (3, 3), unscaled variance of each
    scale element per unit rate-noise density).
    """
    scale, var = np.zeros((3, 3)), np.zeros((3, 3))
    for k in range(3):
        rows = rot.axis == k
        design = np.column_stack([rot.duration_s[rows], rot.sign[rows] * TURN_ARCSEC])
        w = 1.0 / rot.duration_s[rows]  # angle noise variance grows with T
        for i in range(3):
            coef, cov, _ = _wls(design, rot.pulses[rows, i], w)
            scale[i, k], var[i, k] = coef[1], cov[1, 1]
    return scale, var


def fit_accelerometers(
    six: SixPositionData, site: Site, turn: NDArray
) -> tuple[NDArray, NDArray, NDArray, NDArray, int]:
    """Alternate between the accelerometer model and each position's transverse force.

    Returns (K (3, 4) rows [K0, KX, KY, KZ], covariances (3, 4, 4), force at heading 0
    (6, 3), residuals (6, 4, 3) pulses/s, iterations).
    """
    g = site.gravity_ms2
    basis = _transverse_basis(six)
    up = np.zeros((6, 3))
    up[np.arange(6), six.up_axis] = six.up_sign
    tau = np.zeros((6, 2))
    w = six.duration_s.reshape(-1)
    iteration = 0
    while iteration < MAX_ITERATIONS:
        iteration += 1
        axial = np.sqrt(np.maximum(g**2 - np.sum(tau**2, axis=1), 0.0))
        f0 = axial[:, None] * up + np.einsum("pab,pb->pa", basis, tau)
        force = np.einsum("pkab,pb->pka", turn, f0).reshape(-1, 3)
        design = np.column_stack([np.ones(len(force)), force])
        coefs, covs, res = zip(
            *(_wls(design, six.accel[..., j].reshape(-1), w) for j in range(3)), strict=True
        )
        k_mat = np.array(coefs)
        k0, ka = k_mat[:, 0], k_mat[:, 1:]
        equiv = np.linalg.norm(ka, axis=1)
        new_tau = np.zeros_like(tau)
        for p in range(6):
            known = k0 + (turn[p] @ (axial[p] * up[p])) @ ka.T  # (4, 3)
            y = ((six.accel[p] - known) / equiv).reshape(-1)
            a = np.einsum("ja,kab,bc->kjc", ka, turn[p], basis[p]) / equiv[None, :, None]
            wp = np.repeat(six.duration_s[p], 3)
            new_tau[p], _, _ = _wls(a.reshape(-1, 2), y, wp)
        step = np.max(np.abs(new_tau - tau))
        tau = new_tau
        if step < 1e-13 * g:
            break
    residual = np.stack(res, axis=-1).reshape(6, 4, 3)
    return k_mat, np.array(covs), f0, residual, iteration


def _orthonormal_across(direction: NDArray, hint: NDArray) -> NDArray:
    """(…, 3, 2): two unit vectors perpendicular to unit ``direction``, the first near ``hint``."""
    q1 = hint - np.sum(hint * direction, axis=-1, keepdims=True) * direction
    q1 /= np.linalg.norm(q1, axis=-1, keepdims=True)
    return np.stack([q1, np.cross(direction, q1)], axis=-1)


def _gyro_design(
    six: SixPositionData, site: Site, turn: NDArray, f0: NDArray, gyro_scale: NDArray
) -> tuple[NDArray, NDArray, NDArray]:
    """Design matrix, observations and across-bases for the linear gyro fit.

    Row (p, k, i): N/K_i − ωv·c_i·M f̂0 = D0_i + D_i·f/g + c_i·M·Q_p·v_p.
    Columns: D0 (3), D (9, row-major), v_p (6 × 2).
    """
    k_i = np.linalg.norm(gyro_scale, axis=1)
    cos = gyro_scale / k_i[:, None]
    up_hat = f0 / np.linalg.norm(f0, axis=1, keepdims=True)
    across = _orthonormal_across(up_hat, _transverse_basis(six)[..., 0])  # (6, 3, 2)
    force = np.einsum("pkab,pb->pka", turn, f0)  # (6, 4, 3)
    vertical = site.vertical_rate_deg_h * np.einsum("pkab,pb->pka", turn, up_hat)
    rows, ys = [], []
    for p in range(6):
        for k in range(4):
            h = turn[p, k] @ across[p]  # (3, 2)
            for i in range(3):
                row = np.zeros(24)
                row[i] = 1.0
                row[3 + 3 * i : 6 + 3 * i] = force[p, k] / STANDARD_GRAVITY
                row[12 + 2 * p : 14 + 2 * p] = cos[i] @ h
                rows.append(row)
                ys.append(six.gyro[p, k, i] / k_i[i] - cos[i] @ vertical[p, k])
    return np.array(rows), np.array(ys), across


def fit_gyros(
    six: SixPositionData, site: Site, turn: NDArray, f0: NDArray, gyro_scale: NDArray
) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray, float]:
    """Linear fit of gyro bias, g-sensitivity and horizontal earth rate per position.

    Two passes: the second weights each gyro by its own noise from the first.
    Returns (coefficients (24,), covariance (24, 24), residuals (6, 4, 3) deg/h,
    noise density (3,) (deg/h)·√s, horizontal earth rate at heading 0 (6, 3) deg/h,
    weighted RSS of the first pass).
    """
    design, y, across = _gyro_design(six, site, turn, f0, gyro_scale)
    w_point = np.repeat(six.duration_s.reshape(-1), 3)
    gyro_of_row = np.tile(np.arange(3), 24)
    dof_per_gyro = (len(y) - design.shape[1]) / 3.0
    density = np.ones(3)
    rss_first = 0.0
    for pass_no in range(2):
        w = w_point / density[gyro_of_row] ** 2
        coef, cov, res = _wls(design, y, w)
        if pass_no == 0:
            rss_first = float(np.sum(w * res**2))
        density = np.sqrt(
            np.bincount(gyro_of_row, w_point * res**2, minlength=3) / max(dof_per_gyro, 1.0)
        )
        density = np.maximum(density, 1e-12)
    horizontal = np.einsum("pab,pb->pa", across, coef[12:].reshape(6, 2))
    return coef, cov, res.reshape(6, 4, 3), density, horizontal, rss_first


def fit(six: SixPositionData, rot: RotationData, site: Site) -> FitResult:
    """Weighted least-squares calibration of all six sensors."""
    gyro_scale, scale_var = fit_rotation(rot)
    trials = []
    for sense in (1, -1):
        turn = heading_rotations(six, sense)
        accel = fit_accelerometers(six, site, turn)
        gyro = fit_gyros(six, site, turn, accel[2], gyro_scale)
        trials.append((gyro[-1], sense, accel, gyro))
    _, sense, accel, gyro = min(trials, key=lambda t: t[0])
    k_mat, k_cov, f0, accel_res, iterations = accel
    coef, cov, gyro_res, gyro_density, horizontal, _ = gyro

    accel_scale = k_mat[:, 1:]
    accel_equiv = np.linalg.norm(accel_scale, axis=1)
    accel_res_ms2 = accel_res / accel_equiv
    w = six.duration_s[..., None]
    dof_accel = (24 - 4) - 12 / 3  # per channel: own 4 coefficients, share of 12 tilts
    accel_density = np.sqrt(np.sum(w * accel_res_ms2**2, axis=(0, 1)) / dof_accel)
    accel_var = k_cov * (accel_density * accel_equiv)[:, None, None] ** 2
    std = np.sqrt(np.diag(cov))
    k_i = np.linalg.norm(gyro_scale, axis=1)
    model = SensorModel(
        accel_bias=k_mat[:, 0],
        accel_scale=accel_scale,
        gyro_scale=gyro_scale,
        gyro_bias_deg_h=coef[:3],
        gyro_g_sensitivity_deg_h_per_g=coef[3:12].reshape(3, 3),
    )
    sigma = {
        "accelerometer.bias": np.sqrt(accel_var[:, 0, 0]),
        "accelerometer.scale": np.sqrt(np.diagonal(accel_var, axis1=1, axis2=2)[:, 1:]),
        "gyro.scale": np.sqrt(scale_var) * (k_i * gyro_density)[:, None],
        "gyro.bias_deg_h": std[:3],
        "gyro.g_sensitivity_deg_h_per_g": std[3:12].reshape(3, 3),
    }
    return FitResult(
        model=model,
        sigma=sigma,
        heading_sense=sense,
        force_at_zero=f0,
        horizontal_rate_at_zero=horizontal,
        accel_residual_ug=accel_res_ms2 / STANDARD_GRAVITY * 1e6,
        gyro_residual_deg_h=gyro_res,
        accel_density_ms2_rts=accel_density,
        gyro_density_deg_h_rts=gyro_density,
        iterations=iterations,
    )
