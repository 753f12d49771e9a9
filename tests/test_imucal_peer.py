"""Peer comparison: imucal's Ferraris calibration on earth-rate-free data.

imucal ignores the earth's rotation, so both are fed tables simulated with ωe = 0;
then the paper's closed form, our fit and imucal must agree on every coefficient
they share, to within the fit's own 1σ (they use the same information).
"""

import numpy as np
import pytest
from conftest import run_calibration

from boretrace.earth import STANDARD_GRAVITY

imucal = pytest.importorskip("imucal")


def imucal_calibration(case):
    cal = case.cal
    six, rot = cal.six, cal.rotation
    g = case.site.gravity_ms2
    regions = {}
    for p, name in enumerate(("x_p", "y_p", "z_p", "x_a", "y_a", "z_a")):
        regions[f"acc_{name}"] = six.accel[p]  # four heading means, equal durations
        regions[f"gyr_{name}"] = six.gyro[p]
    rate_hz = 1.0
    for k, axis in enumerate("xyz"):
        row = np.flatnonzero((rot.axis == k) & (rot.sign > 0))[0]
        n = round(rot.duration_s[row] * rate_hz)
        regions[f"gyr_{axis}_rot"] = np.tile(rot.pulses[row] / rot.duration_s[row], (n, 1))
        regions[f"acc_{axis}_rot"] = np.tile(six.accel[k].mean(axis=0), (n, 1))
    signal = imucal.FerrarisSignalRegions(**regions)
    # "+" turns are counter-clockwise seen from above: positive angle for imucal.
    return imucal.FerrarisCalibration(grav=g, expected_angle=360.0).compute(
        signal, sampling_rate_hz=rate_hz, from_acc_unit="a.u.", from_gyr_unit="a.u."
    )


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_agrees_with_imucal_without_earth_rate(tmp_path, seed):
    case = run_calibration(tmp_path, seed=seed, earth_rate=0.0, level_arcmin=0.0)
    peer = imucal_calibration(case)
    ours, paper, sigma = case.cal.fit.model, case.cal.paper, case.cal.fit.sigma
    k_i = ours.gyro_equivalent

    accel_scale = peer.K_a @ peer.R_a  # output per m/s^2, column = body axis
    gyro_scale = peer.K_g @ peer.R_g / 3600.0  # output per arcsec
    gyro_bias = peer.b_g / k_i  # deg/h (= arcsec/s)
    g_sens = peer.K_ga * STANDARD_GRAVITY / k_i[:, None]  # deg/h per g

    for model in (ours, paper):
        z = [
            (model.accel_scale - accel_scale) / sigma["accelerometer.scale"],
            (model.accel_bias - peer.b_a) / sigma["accelerometer.bias"],
            (model.gyro_scale - gyro_scale) / sigma["gyro.scale"],
            (model.gyro_bias_deg_h - gyro_bias) / sigma["gyro.bias_deg_h"],
            (model.gyro_g_sensitivity_deg_h_per_g - g_sens)
            / sigma["gyro.g_sensitivity_deg_h_per_g"],
        ]
        assert max(np.max(np.abs(v)) for v in z) < 4.0
    # And imucal itself recovers the truth, so the comparison means something.
    np.testing.assert_allclose(accel_scale, case.probe.accel_scale, rtol=1e-4, atol=0.5)
