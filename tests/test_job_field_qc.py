"""Field QC (issue 22): the in/out statistical test finds a probe that changed between the
legs on the virtual instrument (a housing misalignment, a gyro bias step at TD) where the
fixed tolerances do not, and stays quiet on clean runs; the warnings on spacing,
reachable azimuth accuracy, the flask limit and the temperature rate."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from boretrace.errors import InputError
from boretrace.job.field_qc import (
    P95,
    QcSettings,
    azimuth_warning,
    flask_warning,
    inout_test,
    model_bias_priors,
    rate_warning,
    read_qc,
    spacing_warning,
    temperature_rate_c_min,
)
from boretrace.sim.changes import ProbeChanges
from boretrace.sim.inout_trial import grade, simulate
from boretrace.uncertainty.model import MODELS_DIR, model_from_document

SEEDS = range(8)
MATCHED = QcSettings(
    gyro_bias_deg_h=0.0, gyro_random_deg_h=0.005, accel_bias_ug=0.0, accel_random_ug=5.0,
    misalignment_deg=0.0,
)  # fmt: skip
"""Priors that match the virtual probe: its bias instability, a perfect calibration."""


@pytest.fixture(scope="module")
def clean():
    return [simulate(seed, ProbeChanges()) for seed in SEEDS]


def test_a_housing_misalignment_is_found_by_the_test_not_the_tolerances(clean):
    tilted = [simulate(seed, ProbeChanges((0.08, 0.03))) for seed in SEEDS]  # ≤ 0.17 deg
    graded = [grade(s, QcSettings()) for s in tilted]
    assert all(t.pairs >= 10 for t in graded)
    # seed 0's toolfaces happen to put the tilt mostly into azimuth (0.02 deg in
    # inclination), which the generous model priors absorb: 7 of the 8 runs are flagged
    assert sum(t.test_flags for t in graded) >= len(graded) - 1
    assert sum(t.tolerance_flags for t in graded) == 0  # 0.23 deg inclination never trips
    assert all(grade(s, MATCHED).test_flags for s in tilted)
    assert sum(grade(s, QcSettings()).test_flags for s in clean) == 0


def test_a_gyro_bias_step_at_td_is_found_with_priors_that_fit_the_probe(clean):
    stepped = [simulate(seed, ProbeChanges(gyro_bias_change_deg_h=(0.15, -0.15, 0.1)))
               for seed in SEEDS]  # fmt: skip
    found = sum(grade(s, MATCHED).test_flags for s in stepped)
    false = sum(grade(s, MATCHED).test_flags for s in clean)
    assert found >= len(SEEDS) - 1 and false <= 1


def test_the_clean_test_statistic_follows_chi_square_when_the_priors_fit(clean):
    p = np.array([grade(s, MATCHED).p_value for s in clean])
    assert np.all((p > 0.001) & (p < 0.9999))  # neither flagging nor far too generous


def test_inout_test_arithmetic():
    z = np.array([1.0, -2.0, 0.5])
    test = inout_test(z, np.array([3.0, np.nan, 1.0]), np.array([True, False, True]), 0.01)
    assert test.chi2 == pytest.approx(1 + 4 + 0.25 + 9 + 1) and test.dof == 5
    assert test.p_value == pytest.approx(0.00935, abs=5e-5)  # chi-square 15.25, 5 dof
    assert test.status == "fail" and "chi-square 15.2 on 5" in test.describe()
    assert inout_test(np.zeros(0), np.zeros(0), np.zeros(0, bool), 0.01).status == "not compared"


def test_spacing_and_azimuth_reachability_warnings():
    assert spacing_warning(np.arange(0.0, 301.0, 30.0), 30.0) is None
    text = spacing_warning(np.arange(100.0, 3001.0, 100.0), 30.0)
    assert "29 of 29 intervals exceed 30 m" in text
    inc = np.full(10, 30.0)
    # σ 0.3 deg: P95 0.59 deg passes; σ 0.87 deg (a FOG near 80 deg N): ±1.5 unreachable
    assert azimuth_warning(np.full(10, 0.3), inc, 34.0, 1.5)[0] is None
    text, worst = azimuth_warning(np.full(10, 0.87), inc, 80.0, 1.5)
    assert worst == pytest.approx(P95 * 0.87) and "not reachable" in text and "80.00" in text


def test_flask_and_temperature_rate_warnings():
    s = QcSettings(flask_limit_c=85.0, flask_margin_c=10.0)
    seq, md = np.arange(5), np.array([0, 100, 200, 300, np.nan])
    assert flask_warning(np.array([20, 40, 60, 70, 74.9]), md, seq, s) is None
    assert "within 10 degC" in flask_warning(np.array([20, 40, 60, 80, 70]), md, seq, s)
    passed = flask_warning(np.array([20, 86, 90, 80, 70]), md, seq, s)
    assert "passed the flask limit 85 degC: from record 1, peak 90.0 degC" in passed
    t = np.arange(5) * 60.0
    rate = temperature_rate_c_min(np.array([20.0, 21.0, 22.0, 25.0, 28.0]), t)
    assert rate == pytest.approx([1.0, 1.0, 2.0, 3.0, 3.0])
    used = np.ones(5, bool)
    text = rate_warning(rate, used, seq, s, (15.0, 26.0), np.array([20, 21, 22, 25, 28.0]))
    assert "outside the calibrated -1 to 1 degC/min at 3 used stations" in text[0]
    assert "outside the thermal calibration's 15 to 26 degC at 1" in text[1]


def test_qc_block_is_checked():
    assert read_qc(None, "job.json") == QcSettings()
    assert read_qc({"min_pairs": 6}, "job.json").min_pairs == 6
    for block, field in (
        ({"min_pairs": 2.5}, "qc.min_pairs"),
        ({"significance": 2}, "qc.significance"),
        ({"pairs": 3}, "qc"),
        ({"temp_rate_min_c_min": 2}, "qc.temp_rate_min_c_min"),
    ):
        with pytest.raises(InputError) as err:
            read_qc(block, "job.json")
        assert err.value.field == field


def test_the_bias_priors_come_from_the_error_model_unless_the_job_sets_them():
    doc = yaml.safe_load((MODELS_DIR / "boretrace-fog.yaml").read_text())
    measured = {"GBXY-TI1": 0.005, "GBXY-TI2": 0.005, "GBZ": 0.007, "ABXY-TI1": 0.7,
                "ABXY-TI2": 0.7, "ABZ": 0.6}  # fmt: skip
    for term in doc["terms"]:
        term["magnitude"] = measured.get(term["name"], term["magnitude"])
    doc["name"] = "boretrace-fog-7-test"
    model = model_from_document(doc, "test")
    settings, sources = model_bias_priors(QcSettings(), model, None)
    assert settings.gyro_bias_deg_h == pytest.approx(0.007)
    assert settings.accel_bias_ug == pytest.approx(0.7)
    assert settings.gyro_random_deg_h == QcSettings().gyro_random_deg_h  # not the model's
    assert (
        sources["gyro_bias_deg_h"] == "error model boretrace-fog-7-test (GBXY-TI1, GBXY-TI2, GBZ)"
    )
    block = {"accel_bias_ug": 3.0}
    settings, sources = model_bias_priors(read_qc(block, "job.json"), model, block)
    assert settings.accel_bias_ug == 3.0 and sources["accel_bias_ug"] == "job.json qc"
    assert settings.gyro_bias_deg_h == pytest.approx(0.007)
    # a model without sensor bias terms leaves the defaults
    bare = dict(doc, terms=[t for t in doc["terms"] if not t["name"].startswith(("GB", "AB"))])
    settings, sources = model_bias_priors(QcSettings(), model_from_document(bare, "t"), None)
    assert settings == QcSettings() and set(sources.values()) == {"default"}
