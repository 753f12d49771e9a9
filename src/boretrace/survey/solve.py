"""Static gyrocompass survey solution: calibrated outputs → inclination, azimuth, toolface.

The calibration is applied by full 3×3 inversion with the g-sensitive gyro drift
removed (``SensorModel``); the attitude comes from :func:`attitude.gyrocompass`.
The 1σ errors propagate each channel's white noise over the station's averaging
time through the whole solution by central differences, so they include the
geometry (latitude, attitude) exactly to first order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..attitude import angles_from_body, closure, gyrocompass, wrap180
from ..sensors import SensorModel

ANGLES = ("inc_deg", "azi_deg", "gtf_deg", "gyro_tf_deg")


@dataclass(frozen=True)
class NoiseDensity:
    """White noise of each channel, as rate noise density (σ of a T-second mean · √T)."""

    gyro_deg_h_rts: NDArray  # (3,)
    accel_ms2_rts: NDArray  # (3,)

    def output_sigma(self, model: SensorModel, duration_s: NDArray) -> NDArray:
        """1σ of each of the six mean outputs (g1..g3, a1..a3), pulses/s, shape (n, 6)."""
        per_rts = np.concatenate(
            [
                model.gyro_equivalent * self.gyro_deg_h_rts,
                model.accel_equivalent * self.accel_ms2_rts,
            ]
        )
        return per_rts / np.sqrt(np.asarray(duration_s, dtype=float))[:, None]


def solve_outputs(model: SensorModel, gyro: NDArray, accel: NDArray) -> dict[str, NDArray]:
    """Angles and closures from raw mean outputs (pulses/s), vectorised over stations."""
    force = model.specific_force(accel)
    rate = model.angular_rate(gyro, force)
    result = angles_from_body(gyrocompass(force, rate))
    result.update(closure(force, rate))
    return result


def angle_sigma(
    model: SensorModel, gyro: NDArray, accel: NDArray, sigma_out: NDArray
) -> dict[str, NDArray]:
    """1σ of each angle from independent output noise ``sigma_out`` (n, 6), first order."""
    raw = np.concatenate([gyro, accel], axis=1)
    var = {name: np.zeros(len(raw)) for name in ANGLES}
    for c in range(6):
        step = np.zeros_like(raw)
        step[:, c] = 1e-3 * sigma_out[:, c]
        up = solve_outputs(model, *np.split(raw + step, 2, axis=1))
        down = solve_outputs(model, *np.split(raw - step, 2, axis=1))
        for name in ANGLES:
            slope = wrap180(up[name] - down[name]) / 2e-3
            var[name] += slope**2
    return {f"sigma_{name}": np.sqrt(v) for name, v in var.items()}
