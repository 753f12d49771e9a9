"""The PT100 chain against constructed truth: CVD against IEC 60751 table values, the
simulated MAX31865 (15-bit truncation, R_ref and probe within tolerance) meeting ±0.2 °C
from 0 to 300 °C only after the per-probe calibration, and ``boretrace rtd calibrate``."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

from boretrace.cli import main
from boretrace.device.messages import Config
from boretrace.errors import InputError
from boretrace.rtd import (
    CVD_A,
    CVD_B,
    R_REF_OHM,
    Converter,
    cvd_resistance,
    cvd_temperature,
    fit_correction,
)

SPAN = np.linspace(0.0, 300.0, 601)


def test_cvd_matches_the_iec_table_and_inverts():
    # IEC 60751 table: -100 °C 60.26 Ω, 0 °C 100.00, 100 °C 138.51, 300 °C 212.05
    assert cvd_resistance([-100.0, 0.0, 100.0, 300.0]) == pytest.approx(
        [60.2558, 100.0, 138.5055, 212.0515], abs=1e-4
    )
    t = np.linspace(-50.0, 400.0, 451)
    assert np.max(np.abs(cvd_temperature(cvd_resistance(t)) - t)) < 1e-9
    assert float(cvd_temperature(100.0)) == pytest.approx(0.0, abs=1e-12)


def test_a_converter_truncates_its_code():
    conv = Converter()
    code = conv.codes(100.0)
    assert code == np.floor(138.5055 / R_REF_OHM * 32768)
    lsb_c = R_REF_OHM / 32768 / (100.0 * CVD_A)
    err = conv.reading(SPAN) - SPAN
    assert np.all(err <= 1e-9) and np.all(err > -1.1 * lsb_c)  # truncation reads low


def test_reference_resistor_error_alone_breaks_the_accuracy():
    conv = Converter(r_ref_ohm=R_REF_OHM * (1 - 1e-3))  # 0.1 % low: R reads 0.1 % high
    assert np.max(np.abs(conv.reading(SPAN) - SPAN)) > 0.2


def test_two_point_calibration_meets_0_2_degC_on_every_simulated_probe():
    rng = np.random.default_rng(7)
    worst_raw, worst_cal = 0.0, 0.0
    for _ in range(40):
        conv = Converter.random(rng)
        ref = np.array([0.01, 280.0])  # ice point and a hot bath
        cal = fit_correction(ref, conv.reading(ref))
        assert np.all(np.abs(cal.residuals_c) < 1e-9)  # two points: exact
        worst_raw = max(worst_raw, np.max(np.abs(conv.reading(SPAN) - SPAN)))
        worst_cal = max(worst_cal, np.max(np.abs(cal.correct(conv.reading(SPAN)) - SPAN)))
    assert worst_cal < 0.2 < worst_raw


def test_three_points_fit_the_probes_cvd():
    conv = Converter(r0_ohm=100.05, a=CVD_A * 1.003, b=CVD_B * 0.99, r_ref_ohm=430.3)
    ref = np.array([0.0, 150.0, 300.0])
    cal = fit_correction(ref, conv.reading(ref), fit_cvd=True)
    assert cal.max_residual_c < 0.05
    cvd = cal.cvd
    assert cvd["r0_ohm"] == pytest.approx(100.05 * R_REF_OHM / 430.3, abs=0.02)
    assert cvd["a"] == pytest.approx(CVD_A * 1.003, rel=6e-4)  # quantisation-limited
    fitted = cvd_temperature(cvd_resistance(conv.reading(SPAN)), cvd["r0_ohm"], cvd["a"], cvd["b"])
    assert np.max(np.abs(fitted - SPAN)) < 0.05


def test_bad_points_are_input_errors():
    with pytest.raises(InputError, match="at least two"):
        fit_correction([25.0], [25.3])
    with pytest.raises(InputError, match="1 degC apart"):
        fit_correction([25.0, 25.1], [25.3, 25.3])
    with pytest.raises(InputError, match="three or more"):
        fit_correction([0.0, 300.0], [0.2, 300.5], fit_cvd=True)


def test_cli_writes_the_firmwares_correction(tmp_path):
    conv = Converter(r_ref_ohm=R_REF_OHM * 1.001, r0_ohm=100.04)
    ref = np.array([0.0, 150.0, 290.0])
    points = tmp_path / "points.csv"
    rows = "\n".join(f"{r},{int(c)}" for r, c in zip(ref, conv.codes(ref), strict=True))
    points.write_text("ref_temp_c,code\n" + rows + "\n")
    out = tmp_path / "rtd.json"
    res = CliRunner().invoke(main, ["rtd", "calibrate", str(points), "--cvd", "-o", str(out)])
    assert res.exit_code == 0, res.output
    doc = json.loads(out.read_text())
    expect = fit_correction(ref, conv.reading(ref))
    assert doc["rtd_offset_c"] == pytest.approx(expect.offset_c, abs=5e-4)
    assert doc["rtd_gain"] == pytest.approx(expect.gain, abs=5e-7)
    assert doc["rtd_gain_ppm"] == round(doc["rtd_gain"] * 1e6) and doc["raw"] == "code"
    assert Config(rtd_offset_c=doc["rtd_offset_c"], rtd_gain=doc["rtd_gain"]).problem(0) != 12
    corrected = doc["rtd_gain"] * conv.reading(SPAN) + doc["rtd_offset_c"]
    assert np.max(np.abs(corrected - SPAN)) < 0.2
    assert "--rtd-offset" in res.output


@pytest.mark.parametrize(
    "text",
    ["ref_temp_c,raw_temp_c\n0,0.3\n300,455.0\n", "ref_temp_c,code\n0,7620\n300,32768\n"],
)
def test_cli_refuses_a_reading_outside_the_converters_range(tmp_path, text):
    points = tmp_path / "points.csv"
    points.write_text(text)
    out = tmp_path / "rtd.json"
    res = CliRunner().invoke(main, ["rtd", "calibrate", str(points), "-o", str(out)])
    assert res.exit_code == 2
    assert "points.csv:3" in res.output and len(res.output.strip().splitlines()) == 1
    assert not out.exists()
