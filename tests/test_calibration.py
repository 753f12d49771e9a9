"""Calibration recovers the virtual probe's true coefficients."""

import dataclasses
import json

import numpy as np
import pytest
from conftest import run_calibration

from boretrace.calfile import model_to_dict
from boretrace.calibration import document
from boretrace.calibration.report import write_report
from boretrace.sim.probe import NoiseSpec

SILENT = NoiseSpec(0.0, 0.0, 0.0, 0.0)
FIELDS = (
    ("accelerometer.bias", "accel_bias"),
    ("accelerometer.scale", "accel_scale"),
    ("gyro.scale", "gyro_scale"),
    ("gyro.bias_deg_h", "gyro_bias_deg_h"),
    ("gyro.g_sensitivity_deg_h_per_g", "gyro_g_sensitivity_deg_h_per_g"),
)


def assert_same_model(a, b, rtol=1e-9, atol=1e-9):
    for _, attr in FIELDS:
        np.testing.assert_allclose(
            getattr(a, attr), getattr(b, attr), rtol=rtol, atol=atol, err_msg=attr
        )


def test_noiseless_level_table_closed_form_and_fit_are_exact(tmp_path):
    case = run_calibration(tmp_path, noise=SILENT, level_arcmin=0.0)
    assert_same_model(case.cal.fit.model, case.probe)
    assert_same_model(case.cal.paper, case.probe)


def test_noiseless_fit_is_exact_despite_levelling_error_and_unequal_turns(tmp_path):
    case = run_calibration(tmp_path, noise=SILENT, level_arcmin=6.0, turn_durations=(50.0, 80.0))
    assert_same_model(case.cal.fit.model, case.probe, rtol=1e-8, atol=1e-8)
    # The paper's eq. 49 keeps (T+ - T-) x rate in the scale; eq. 58 keeps the tilt leak.
    paper = case.cal.paper
    rel = np.abs(np.diag(paper.gyro_scale) / np.diag(case.probe.gyro_scale) - 1)
    assert np.all(rel > 1e-6)
    leak = np.abs(
        paper.gyro_g_sensitivity_deg_h_per_g - case.probe.gyro_g_sensitivity_deg_h_per_g
    ).max()
    assert leak > 1e-3  # deg/h/g: 6' of tilt leaks ~0.02 deg/h of horizontal earth rate


@pytest.mark.parametrize("heading_sign", [1.0, -1.0])
def test_turntable_heading_sense_is_found(tmp_path, heading_sign):
    case = run_calibration(tmp_path, noise=SILENT, level_arcmin=4.0, heading_sign=heading_sign)
    assert case.cal.fit.heading_sense == heading_sign
    assert_same_model(case.cal.fit.model, case.probe, rtol=1e-8, atol=1e-8)


def test_setup_is_recovered_levelling_and_horizontal_earth_rate(tmp_path):
    case = run_calibration(tmp_path, level_arcmin=5.0)
    d = case.cal.diagnostics
    np.testing.assert_allclose(d.levelling_arcmin, 5.0, atol=0.05)
    np.testing.assert_allclose(d.horizontal_rate_deg_h, case.site.horizontal_rate_deg_h, atol=0.1)
    assert case.cal.status == "pass"


@pytest.mark.parametrize(
    ("latitude", "turns"),
    [
        (34.0, (60.0, 60.0)),
        (-45.0, (60.0, 90.0)),
        (70.0, (60.0, 60.0)),
        (-70.0, (45.0, 60.0)),
        (0.5, (60.0, 60.0)),
    ],
)
def test_coefficients_within_their_sigma(tmp_path, latitude, turns):
    """Over several probes, |error| / sigma behaves like a unit normal for every coefficient."""
    z = []
    for seed in range(6):
        case = run_calibration(tmp_path, seed=seed, latitude=latitude, turn_durations=turns)
        res = case.cal.fit
        for key, attr in FIELDS:
            err = getattr(res.model, attr) - getattr(case.probe, attr)
            z.append((err / res.sigma[key]).ravel())
    z = np.concatenate(z)
    assert np.max(np.abs(z)) < 5.0
    assert 0.7 < np.sqrt(np.mean(z**2)) < 1.4


def test_noise_densities_are_estimated(tmp_path):
    case = run_calibration(tmp_path, seed=3)
    res = case.cal.fit
    np.testing.assert_allclose(
        res.gyro_density_deg_h_rts, case.noise.gyro_density_deg_h_rts, rtol=0.5
    )
    np.testing.assert_allclose(
        res.accel_density_ms2_rts, case.noise.accel_density_ms2_rts, rtol=0.5
    )


def test_realistic_noise_passes_checks(tmp_path):
    case = run_calibration(tmp_path, seed=4, noise=NoiseSpec())
    assert case.cal.status == "pass", [c.to_dict() for c in case.cal.diagnostics.checks]


def test_document_holds_the_required_keys(tmp_path, cal_case):
    doc = document(cal_case.cal, {"six_position": "six.csv", "rotation": "rot.csv"})
    doc = json.loads(json.dumps(doc))  # must be plain JSON
    assert doc["format"] == "boretrace-calibration" and doc["version"] == 1
    assert np.shape(doc["accelerometer"]["bias"]) == (3,)
    assert np.shape(doc["accelerometer"]["scale"]) == (3, 3)
    assert np.shape(doc["gyro"]["scale"]) == (3, 3)
    assert np.shape(doc["gyro"]["bias_deg_h"]) == (3,)
    assert np.shape(doc["gyro"]["g_sensitivity_deg_h_per_g"]) == (3, 3)
    assert {"latitude_deg", "height_m", "gravity_ms2"} <= set(doc["site"])
    assert set(doc["residuals"]) == {"X+", "Y+", "Z+", "X-", "Y-", "Z-"}
    assert np.shape(doc["residuals"]["X+"]["gyro_deg_h"]) == (4, 3)
    assert np.shape(doc["residuals"]["Z-"]["accel_sd_ug"]) == (3,)
    assert doc["closed_form"].keys() == model_to_dict(cal_case.probe).keys()
    assert {c["status"] for c in doc["checks"]} <= {"pass", "warn", "fail"}
    assert "units" in doc and "gyro.scale" in doc["units"]


def test_report_is_written_with_plots(tmp_path, cal_case):
    page = write_report(cal_case.cal, tmp_path / "rep", {"six_position": "a", "rotation": "b"})
    text = page.read_text()
    for needle in (
        "Misalignment",
        "asymmetry",
        "gravity_closure",
        "earth_rate_h_closure",
        "residuals.png",
        "Closed form vs fit",
    ):
        assert needle in text
    for png in ("residuals.png", "closure.png"):
        assert (tmp_path / "rep" / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_sensor_shows_in_checks(tmp_path):
    """A wobbling point (gyro 2 off by 2 deg/h at one heading) must fail the residual rule."""
    import boretrace.calibration as calmod
    from boretrace.calibration.data import rotation_data, six_position_data
    from boretrace.tables import ROTATION, SIX_POSITION, read_table

    case = run_calibration(tmp_path)
    table = read_table(case.six_path, SIX_POSITION)
    data = six_position_data(table)
    gyro = data.gyro.copy()
    gyro[2, 1, 1] += 2.0 * case.probe.gyro_equivalent[1]
    bad = dataclasses.replace(data, gyro=gyro)
    cal = calmod.calibrate(bad, rotation_data(read_table(case.rot_path, ROTATION)), case.site)
    statuses = {c.limit.name: c.status for c in cal.diagnostics.checks}
    assert statuses["gyro_residual"] == "fail"
    assert cal.status == "fail"
