"""The paper's closed-form calibration (eqs. 31, 45–51 and 53–58, corrected).

Kept as the paper states it, so it can be compared with the fit: the four headings
are averaged with equal weight (eq. 31), the gyro scale comes from the plain
difference of equal-time turns (eq. 49), and the g-sensitivity is divided by g
(the paper's eq. 58 omits it) and by K_i (eq. 53 applies it, eq. 58 drops it).
"""

from __future__ import annotations

import numpy as np

from ..earth import STANDARD_GRAVITY, Site
from ..sensors import SensorModel
from .data import RotationData, SixPositionData

TURN_ARCSEC = 360.0 * 3600.0


def gyro_scale_eq49(rot: RotationData) -> np.ndarray:
    """KX_i, KY_i, KZ_i = (N_i(+) − N_i(−)) / 720 / 3600, repeated turns averaged."""
    scale = np.zeros((3, 3))
    for k in range(3):
        plus = rot.pulses[(rot.axis == k) & (rot.sign > 0)].mean(axis=0)
        minus = rot.pulses[(rot.axis == k) & (rot.sign < 0)].mean(axis=0)
        scale[:, k] = (plus - minus) / (2.0 * TURN_ARCSEC)
    return scale


def closed_form(six: SixPositionData, rot: RotationData, site: Site) -> SensorModel:
    """Calibrate by the paper's formulas; positions in the order X+, Y+, Z+, X−, Y−, Z−."""
    g = site.gravity_ms2
    f_acc = six.accel.mean(axis=1)  # eq. 31, (6, 3)
    f_gyro = six.gyro.mean(axis=1)
    k0 = f_acc.mean(axis=0)  # eq. 45
    accel_scale = ((f_acc[:3] - f_acc[3:]) / (2.0 * g)).T  # eq. 46: column k from k+ and k−
    gyro_scale = gyro_scale_eq49(rot)
    k_i = np.linalg.norm(gyro_scale, axis=1)  # eq. 50
    cosines = gyro_scale / k_i[:, None]  # eq. 51
    vertical = site.vertical_rate_deg_h * np.concatenate([cosines.T, -cosines.T])  # (6, 3)
    corrected = f_gyro / k_i - vertical  # eq. 53
    bias = corrected.mean(axis=0)  # eq. 58, D0
    g_units = g / STANDARD_GRAVITY
    g_sens = ((corrected[:3] - corrected[3:]) / (2.0 * g_units)).T  # eq. 58 with the /g
    return SensorModel(k0, accel_scale, gyro_scale, bias, g_sens)
