"""The measurement module's sensor model (paper eqs. 27–30), forward and inverse.

Accelerometer j:  N_j = K0_j + KX_j·AX + KY_j·AY + KZ_j·AZ   (A: specific force, m/s²)
Gyro i:           N_i = K_i·(D0_i + D_i·A/g) + KX_i·ωX + KY_i·ωY + KZ_i·ωZ

with K_i = |row i of the gyro scale matrix| (pulses per arcsecond), D0 in deg/h
(= arcsec/s), D in deg/h per g (g = 9.80665 m/s²) and ω in deg/h. The same model
drives the virtual probe (forward) and the survey solution (inverse), so both sides
share one statement of the physics.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .earth import STANDARD_GRAVITY


def _vec3(x: ArrayLike) -> NDArray:
    a = np.asarray(x, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"expected 3 values, got shape {a.shape}")
    return a


def _mat3(x: ArrayLike) -> NDArray:
    a = np.asarray(x, dtype=float)
    if a.shape != (3, 3):
        raise ValueError(f"expected a 3x3 matrix, got shape {a.shape}")
    return a


@dataclass(frozen=True)
class SensorModel:
    """Coefficients of the six sensors in the combination frame OXYZ."""

    accel_bias: NDArray  # K0_j, pulses/s
    accel_scale: NDArray  # row j = [KX_j, KY_j, KZ_j], pulses/s per m/s²
    gyro_scale: NDArray  # row i = [KX_i, KY_i, KZ_i], pulses per arcsecond
    gyro_bias_deg_h: NDArray = field(default_factory=lambda: np.zeros(3))  # D0_i
    gyro_g_sensitivity_deg_h_per_g: NDArray = field(default_factory=lambda: np.zeros((3, 3)))

    def __post_init__(self) -> None:
        object.__setattr__(self, "accel_bias", _vec3(self.accel_bias))
        object.__setattr__(self, "accel_scale", _mat3(self.accel_scale))
        object.__setattr__(self, "gyro_scale", _mat3(self.gyro_scale))
        object.__setattr__(self, "gyro_bias_deg_h", _vec3(self.gyro_bias_deg_h))
        g_sens = _mat3(self.gyro_g_sensitivity_deg_h_per_g)
        object.__setattr__(self, "gyro_g_sensitivity_deg_h_per_g", g_sens)

    @property
    def gyro_equivalent(self) -> NDArray:
        """K_i = sqrt(KX_i² + KY_i² + KZ_i²), pulses per arcsecond (paper eq. 50)."""
        return np.linalg.norm(self.gyro_scale, axis=1)

    @property
    def accel_equivalent(self) -> NDArray:
        """K_j = sqrt(KX_j² + KY_j² + KZ_j²), pulses/s per m/s² (paper eq. 47)."""
        return np.linalg.norm(self.accel_scale, axis=1)

    def gyro_drift_deg_h(self, specific_force: ArrayLike) -> NDArray:
        """D0_i + D_i·A/g for each gyro axis, deg/h, shape (..., 3)."""
        a_g = np.asarray(specific_force, dtype=float) / STANDARD_GRAVITY
        return self.gyro_bias_deg_h + a_g @ self.gyro_g_sensitivity_deg_h_per_g.T

    def accel_output(self, specific_force: ArrayLike) -> NDArray:
        """Accelerometer outputs, pulses/s, for body specific force (..., 3) in m/s²."""
        return self.accel_bias + np.asarray(specific_force, dtype=float) @ self.accel_scale.T

    def gyro_output(self, rate_deg_h: ArrayLike, specific_force: ArrayLike) -> NDArray:
        """Gyro outputs, pulses/s, for body rate (deg/h) under body specific force (m/s²)."""
        drift = self.gyro_equivalent * self.gyro_drift_deg_h(specific_force)
        return drift + np.asarray(rate_deg_h, dtype=float) @ self.gyro_scale.T

    def specific_force(self, accel_output: ArrayLike) -> NDArray:
        """Invert the accelerometer model: body specific force, m/s² (full 3×3 inversion)."""
        n = np.asarray(accel_output, dtype=float) - self.accel_bias
        return n @ np.linalg.inv(self.accel_scale).T

    def angular_rate(self, gyro_output: ArrayLike, specific_force: ArrayLike) -> NDArray:
        """Invert the gyro model: body rate, deg/h, with bias and g-sensitive drift removed."""
        drift = self.gyro_equivalent * self.gyro_drift_deg_h(specific_force)
        n = np.asarray(gyro_output, dtype=float) - drift
        return n @ np.linalg.inv(self.gyro_scale).T
