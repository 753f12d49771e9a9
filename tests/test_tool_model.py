"""The probe's own error model from its calibration (uncertainty.tool_model, `calibrate`)."""

from __future__ import annotations

import copy
import json
import subprocess
import sys

import numpy as np
import pytest

from boretrace.earth import STANDARD_GRAVITY
from boretrace.errors import InputError
from boretrace.uncertainty.model import load_model, model_from_dict
from boretrace.uncertainty.tool_model import model_name, tool_model_document

SHA = "ab" * 32


def cal_doc(scale_sigma=2e-3, serial="7001"):
    """A cal.json-like document with known coefficients and σ."""
    k_a, k_g = 1000.0, 1.5
    return {
        "tool_serial": serial,
        "accelerometer": {
            "bias": [1.0, 2.0, 3.0],
            "bias_sigma": [0.02, 0.04, 0.03],
            "scale": (np.eye(3) * k_a).tolist(),
            "scale_sigma": np.full((3, 3), scale_sigma * k_a / 1000).tolist(),
        },
        "gyro": {
            "scale": (np.eye(3) * k_g).tolist(),
            "scale_sigma": np.full((3, 3), 1e-4 * k_g).tolist(),
            "bias_deg_h": [0.1, 0.2, 0.3],
            "bias_deg_h_sigma": [0.003, 0.004, 0.005],
            "g_sensitivity_deg_h_per_g": np.zeros((3, 3)).tolist(),
            "g_sensitivity_deg_h_per_g_sigma": np.full((3, 3), 0.002).tolist(),
        },
        "noise": {"gyro_density_deg_h_rts": [0.3] * 3, "accel_density_ms2_rts": [1e-4] * 3},
    }


def magnitudes(doc, **kw):
    model = model_from_dict(tool_model_document(doc, "cal.json", SHA, **kw), "m.yaml")
    return model, {t.name: t.magnitude for t in model.terms}


def test_magnitudes_are_the_calibration_sigma_in_sensed_units():
    model, mag = magnitudes(cal_doc())
    assert model.name == model_name("7001", SHA) == "boretrace-fog-7001-abababab"
    # accelerometer bias: sigma(K0)/K in m/s² (internal unit), X/Y pair as RMS
    assert mag["ABZ"] == pytest.approx(0.03 / 1000.0)
    assert mag["ABXY-TI1"] == pytest.approx(np.sqrt((0.02**2 + 0.04**2) / 2) / 1000.0)
    assert mag["ASZ"] == pytest.approx(2e-6)  # relative scale
    assert mag["AMZ"] == pytest.approx(2e-6)  # rad
    rad_h = np.pi / 180.0
    assert mag["GBZ"] == pytest.approx(0.005 * rad_h)
    assert mag["GSZ"] == pytest.approx(1e-4)
    assert mag["GGZ"] == pytest.approx(0.002 * rad_h)
    # random terms: noise density over the 60 s dwell
    assert mag["GR"] == pytest.approx(0.3 / np.sqrt(60.0) * rad_h)
    assert mag["AR-1"] == pytest.approx(1e-4 / np.sqrt(60.0))
    assert "SAGE" not in mag and {"DRFR", "XYM1", "XCLA", "XCLH"} <= set(mag)
    # every weighting function is the built-in model's
    base = {t.name: t for t in load_model("boretrace-fog").terms}
    for t in model.terms:
        assert t.azimuth.text == base[t.name].azimuth.text, t.name
        assert t.inclination.text == base[t.name].inclination.text, t.name
    assert STANDARD_GRAVITY > 0


def test_drift_between_calibrations_and_the_temperature_model_enlarge_the_sigma():
    now = cal_doc()
    before = copy.deepcopy(now)
    before["gyro"]["bias_deg_h"] = [0.1, 0.2, 0.3 - 0.04]  # Z bias moved 0.04 deg/h since
    _, plain = magnitudes(now)
    _, drift = magnitudes(now, earlier=[before])
    assert drift["GBZ"] == pytest.approx(np.hypot(0.005, 0.04) * np.pi / 180)
    assert drift["GBXY-TI1"] == pytest.approx(plain["GBXY-TI1"])
    hot = copy.deepcopy(now)
    hot["thermal"] = {
        "coefficients": {
            "gyro.bias_deg_h": {"band_sigma_max": [0.01, 0.01, 0.02], "chi2_dof": [1, 1, 4]}
        }
    }
    _, thermal = magnitudes(hot)
    assert thermal["GBZ"] == pytest.approx(0.02 * 2 * np.pi / 180)  # band σ × √(χ²/dof)


def test_a_missing_sigma_or_another_serial_is_refused():
    doc = cal_doc()
    del doc["gyro"]["bias_deg_h_sigma"]
    with pytest.raises(InputError) as err:
        tool_model_document(doc, "cal.json", SHA)
    assert err.value.field == "gyro.bias_deg_h_sigma"
    with pytest.raises(InputError, match="calibrations of one tool") as err:
        tool_model_document(cal_doc(), "cal.json", SHA, earlier=[cal_doc(serial="7002")])
    assert err.value.field == "tool_serial"


def run(*args, cwd):
    cmd = [sys.executable, "-m", "boretrace", *map(str, args)]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=300)


def test_calibrate_writes_the_model_and_refuses_a_calibration_without_sigma(tmp_path):
    site = ["--latitude", "34", "--height", "100"]
    r = run("simulate", "calibration", *site, "--seed", "3", "-o", "c", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = run("calibrate", "c/six_position.csv", "c/rotation.csv", *site, "--serial", "7001",
            "-o", "c/cal.json", cwd=tmp_path)  # fmt: skip
    assert r.returncode == 0, r.stderr
    written = sorted((tmp_path / "c").glob("boretrace-fog-7001-*.yaml"))
    assert len(written) == 1 and written[0].name in r.stdout
    model = load_model(written[0])
    doc = json.loads((tmp_path / "c" / "cal.json").read_text())
    assert doc["tool_serial"] == "7001"
    k = np.linalg.norm(np.asarray(doc["accelerometer"]["scale"]), axis=1)
    abz = next(t for t in model.terms if t.name == "ABZ").magnitude
    assert abz == pytest.approx(doc["accelerometer"]["bias_sigma"][2] / k[2])
    # a second calibration of the same probe with the first as history
    r = run("calibrate", "c/six_position.csv", "c/rotation.csv", *site, "--serial", "7001",
            "--previous", "c/cal.json", "-o", "d/cal.json", cwd=tmp_path)  # fmt: skip
    assert r.returncode == 0, r.stderr
    # an earlier calibration of another serial is refused, nothing written
    other = json.loads((tmp_path / "c" / "cal.json").read_text()) | {"tool_serial": "9"}
    (tmp_path / "other.json").write_text(json.dumps(other))
    r = run("calibrate", "c/six_position.csv", "c/rotation.csv", *site, "--serial", "7001",
            "--previous", "other.json", "-o", "e/cal.json", cwd=tmp_path)  # fmt: skip
    assert r.returncode == 2 and "tool_serial" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "e").exists() or not any((tmp_path / "e").iterdir())


def test_allan_noise_terms_set_the_gyro_random_term():
    from boretrace.uncertainty.tool_model import allan_gyro_noise

    terms = {
        "channels": {
            c: {
                "angle_random_walk": {"value": 0.004, "unit": "deg/√h"},
                "bias_instability": {"value": 0.003, "unit": "deg/h"},
            }
            for c in ("g1", "g2", "g3")
        }
    }
    allan = allan_gyro_noise(terms, "noise_terms.json")
    assert allan == pytest.approx((0.004, 0.003))
    _, mag = magnitudes(cal_doc(), gyro_allan=allan)
    expected = np.hypot(0.004 * 60.0 / np.sqrt(60.0), 0.003) * np.pi / 180.0
    assert mag["GR"] == pytest.approx(expected)
    terms["channels"]["g2"]["bias_instability"]["unit"] = "pulses/s"
    with pytest.raises(InputError) as err:
        allan_gyro_noise(terms, "noise_terms.json")
    assert err.value.field == "g2.bias_instability.unit"


def test_calibrate_takes_the_gyro_noise_from_boretrace_allan(tmp_path):
    rng = np.random.default_rng(4)
    n, tau0, arw = 20000, 0.1, 0.005  # deg/√h; white rate noise density arw·60 (deg/h)·√s
    rates = rng.normal(0.0, arw * 60.0 / np.sqrt(tau0), (n, 3))
    lines = [f"{k * tau0:.1f},{a:.6f},{b:.6f},{c:.6f}" for k, (a, b, c) in enumerate(rates)]
    (tmp_path / "static.csv").write_text("time_s,g1,g2,g3\n" + "\n".join(lines) + "\n")
    assert run("allan", "static.csv", "-o", "allan", cwd=tmp_path).returncode == 0
    site = ["--latitude", "34", "--height", "100"]
    assert (
        run("simulate", "calibration", *site, "--seed", "3", "-o", "c", cwd=tmp_path).returncode
        == 0
    )
    r = run("calibrate", "c/six_position.csv", "c/rotation.csv", *site, "--serial", "7",
            "--noise", "allan/noise_terms.json", "-o", "c/cal.json", cwd=tmp_path)  # fmt: skip
    assert r.returncode == 0, r.stderr
    model = load_model(next((tmp_path / "c").glob("boretrace-fog-7-*.yaml")))
    gr = next(t for t in model.terms if t.name == "GR").magnitude * 180.0 / np.pi  # deg/h
    assert gr == pytest.approx(arw * 60.0 / np.sqrt(60.0), rel=0.15)  # white noise: B ≈ 0
    r = run("calibrate", "c/six_position.csv", "c/rotation.csv", *site, "--noise",
            "c/cal.json", "-o", "d/cal.json", cwd=tmp_path)  # fmt: skip
    assert (
        r.returncode == 2 and "channels" in r.stderr and not (tmp_path / "d" / "cal.json").exists()
    )
