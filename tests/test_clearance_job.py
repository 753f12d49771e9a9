"""``boretrace process JOB --offsets WELLS.csv``: the new survey's clearance against the
field goes into the run folder and its report."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from test_job_data import build_job

from boretrace.cli import main
from boretrace.job.audit import read_audit


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    return build_job(tmp_path_factory.mktemp("clearance-job"))


@pytest.fixture
def job(case, tmp_path) -> Path:
    target = tmp_path / "job"
    shutil.copytree(case.job_dir, target)
    return target


def wells_file(folder: Path, own_row: bool = True) -> Path:
    """The job's well GT-7 (its survey file need not exist: the run replaces it) and an
    offset drilled from 8 m east towards the job well's direction (60-75° azimuth)."""
    md = np.arange(0.0, 801.0, 30.0)
    inc = np.clip((md - 150.0) / 10.0, 0.0, 25.0)
    rows = "\n".join(f"{m:g},{i:g},70" for m, i in zip(md, inc, strict=True))
    (folder / "X1.csv").write_text("md_m,inc_deg,azi_deg\n" + rows + "\n")
    text = "well,survey,north_m,east_m,hole_diameter_m,model,parent,kickoff_md_m\n"
    if own_row:
        text += "GT-7,planned.csv,0,0,0.216,boretrace-fog,,\n"
    text += "X1,X1.csv,0,8,0.216,GYRO-NS,,\n"
    (folder / "wells.csv").write_text(text)
    return folder / "wells.csv"


def test_process_adds_the_clearance_to_the_run_and_report(job, tmp_path):
    offsets = wells_file(tmp_path)
    result = CliRunner().invoke(main, ["process", str(job), "--offsets", str(offsets)])
    assert result.exit_code == 0, result.output
    assert "clearance: X1: minimum SF" in result.output
    run_dir = next((job / "runs").iterdir())
    with open(run_dir / "clearance.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    with open(run_dir / "survey.csv", newline="") as handle:
        survey = list(csv.DictReader(handle))
    assert [float(r["ref_md_m"]) for r in rows] == [float(s["md_m"]) for s in survey]
    assert {r["offset"] for r in rows} == {"X1"}
    meta = json.loads((run_dir / "clearance.csv.meta.json").read_text())
    assert meta["reference"] == "GT-7" and meta["summary"][0]["offset"] == "X1"
    assert meta["models"]["X1"] == "GYRO-NS"  # the job's well: the probe's own model
    assert meta["models"]["GT-7"].startswith("boretrace-fog-42-")
    page = (run_dir / "report" / "index.html").read_text()
    assert "Clearance against offset wells" in page and "sf_ladder.png" in page
    assert (run_dir / "report" / "sf_ladder.png").read_bytes()[:4] == b"\x89PNG"
    manifest = json.loads((run_dir / "run.json").read_text())
    assert "clearance" in json.dumps(manifest)
    assert "X1.csv" in json.dumps(manifest["inputs"])  # the offsets' surveys are hashed
    entry = read_audit(job)[-1]
    assert any("wells.csv" in str(p) for p in entry["inputs"])


def test_process_without_the_jobs_well_in_the_offsets_file(job, tmp_path):
    offsets = wells_file(tmp_path, own_row=False)
    result = CliRunner().invoke(main, ["process", str(job), "--offsets", str(offsets)])
    assert result.exit_code == 2
    assert "wells.csv: no row for well GT-7" in result.output
    assert not (job / "runs").exists() or not any((job / "runs").iterdir())
