"""Before and after the job (issue 22): the calibration's validity period, the history of
calibrations per serial, the pre-/post-job checks on a reference stand; an expired
calibration or a failed check warns in the run's outputs and is refused where the job
says so."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from click.testing import CliRunner
from test_job_data import build_job, write_cal

from boretrace.cli import main
from boretrace.errors import InputError
from boretrace.job import process_job, update_job
from boretrace.job.cal_history import history
from boretrace.sim.probe import NoiseSpec, random_probe

STAND = (30.0, 120.0)  # a reference stand 30 deg off vertical, azimuth 120 deg


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    return build_job(tmp_path_factory.mktemp("checks"), check_attitude=STAND, post_check=True)


def _dated_cal(path, probe, created):
    write_cal(path, probe, NoiseSpec.quiet())
    doc = json.loads(path.read_text())
    doc["created"] = created
    path.write_text(json.dumps(doc))
    return path


def _run(result) -> dict:
    return json.loads(result.outputs["run"].read_text())


def test_pre_and_post_checks_pass_on_the_right_stand(case):
    update_job(case.job_dir, checks={"stand": {"inc_deg": STAND[0], "azi_deg": STAND[1]}})
    result = process_job(case.job_dir)
    checks = _run(result)["qc"]["checks"]
    assert checks["pre"] == "pass" and checks["post"] == "pass"
    assert [s["when"] for s in checks["stations"]] == ["pre", "post"]
    assert all(abs(s["d_azi_deg"]) < 0.5 and abs(s["d_inc_deg"]) < 0.01 for s in checks["stations"])
    assert not any("-job check" in n for n in result.notes)


def test_a_failed_check_warns_and_is_refused_where_the_job_says(case, tmp_path):
    update_job(case.job_dir, checks={"stand": {"inc_deg": 30.4, "azi_deg": 120.0}})
    result = process_job(case.job_dir)
    warnings = [n for n in result.notes if n.startswith("warning: pre-job check failed")]
    assert len(warnings) == 1 and "tolerance 0.1" in warnings[0]
    assert "warning: pre-job check failed" in (result.run_dir / "report" / "index.html").read_text()
    update_job(
        case.job_dir, checks={"stand": {"inc_deg": 30.4, "azi_deg": 120.0}, "refuse_failed": True}
    )
    runs = set((case.job_dir / "runs").iterdir())
    with pytest.raises(InputError) as err:
        process_job(case.job_dir)
    assert err.value.field == "checks" and "refuse_failed" in err.value.message
    assert set((case.job_dir / "runs").iterdir()) == runs  # nothing written
    update_job(case.job_dir, checks=None)


def test_calibration_validity_default_override_and_refusal(case, tmp_path):
    survey_day = "2026-03-01"  # test_job_data's T0
    old = _dated_cal(tmp_path / "old.json", case.probe, "2025-06-01T00:00:00Z")  # 273 days
    result = process_job(case.job_dir, cal=old)
    validity = _run(result)["qc"]["calibration_validity"]
    assert validity["status"] == "expired" and validity["expires"].startswith("2025-11-28")
    assert validity["survey_time"].startswith(survey_day)
    assert any(n.startswith("warning: calibration of 2025-06-01") for n in result.notes)
    update_job(case.job_dir, calibration={"validity_days": 365})
    assert _run(process_job(case.job_dir, cal=old))["qc"]["calibration_validity"]["status"] == (
        "valid"
    )
    update_job(case.job_dir, calibration={"validity_days": 90, "refuse_expired": True})
    with pytest.raises(InputError) as err:
        process_job(case.job_dir, cal=old)
    assert err.value.field == "created" and "expired" in err.value.message
    update_job(case.job_dir, calibration={"validity_days": "long"})
    with pytest.raises(InputError) as err:
        process_job(case.job_dir, cal=old)
    assert err.value.field == "calibration.validity_days"
    update_job(case.job_dir, calibration=None)


def test_calibration_history_per_serial(tmp_path):
    rng = np.random.default_rng(3)
    probe = random_probe(rng)
    paths = []
    for k, date in enumerate(["2025-01-10", "2025-07-10", "2026-01-10"]):
        path = _dated_cal(tmp_path / f"cal{k}.json", probe, f"{date}T00:00:00Z")
        doc = json.loads(path.read_text())
        doc["gyro"]["bias_deg_h"] = [b + 0.01 * k for b in doc["gyro"]["bias_deg_h"]]
        doc["tool_serial"] = 7001
        path.write_text(json.dumps(doc))
        paths.append(path)
    other = _dated_cal(tmp_path / "other.json", probe, "2025-03-01T00:00:00Z")
    doc = json.loads(other.read_text())
    doc["tool_serial"] = 9
    other.write_text(json.dumps(doc))
    hist = history([paths[2], other, paths[0], paths[1]], serial=7001)
    assert [e.path for e in hist.entries] == paths  # date order, the other serial left out
    assert hist.slope_per_year("gyro.bias_deg_h[0]") == pytest.approx(0.01 / 0.5, rel=0.02)
    out = tmp_path / "history.csv"
    result = CliRunner().invoke(main, ["job", "cal-history", *map(str, paths), "-o", str(out)])
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(out.open()))
    assert [r["serial"] for r in rows] == ["7001"] * 3
    assert float(rows[2]["gyro.bias_deg_h[1] drift_per_year"]) == pytest.approx(
        0.01 / (184 / 365.25), rel=1e-3
    )
    assert out.with_suffix(".png").stat().st_size > 10_000
    mixed = CliRunner().invoke(
        main, ["job", "cal-history", str(paths[0]), str(other), "-o", str(out)]
    )
    assert mixed.exit_code == 2 and "give --serial" in mixed.output
