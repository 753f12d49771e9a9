"""Job processing end to end against constructed truth: a deviated well surveyed in and
out by the virtual probe, a winch log in true time, a tool clock 30 s fast drifting
150 ppm (tests/test_job_data.py)."""

from __future__ import annotations

import json
import shutil
from datetime import timedelta
from pathlib import Path

import numpy as np
import openpyxl
import pytest
from click.testing import CliRunner
from test_job_data import HEIGHT, LATITUDE, SET_UP, build_job, truth_angles, write_cal

from boretrace.cli import main
from boretrace.earth import Site
from boretrace.errors import InputError
from boretrace.importing import import_survey
from boretrace.job import process_job, read_records, update_job
from boretrace.job.audit import read_audit, sha256_file
from boretrace.job.clock import fit_clock
from boretrace.job.depth import read_depth_log
from boretrace.job.folder import ClockCheck
from boretrace.job.merge import merge_depths
from boretrace.sim.probe import NoiseSpec
from boretrace.tables import write_table
from boretrace.trajectory.mincurve import minimum_curvature
from boretrace.uncertainty.model import load_model
from boretrace.uncertainty.propagate import full_matrix, position_covariance

DETERMINISTIC = (
    "stations.csv",
    "records.csv",
    "survey.csv",
    "listing.csv",
    "listing.csv.meta.json",
    "covariance.csv",
    "inout.csv",
)


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    return build_job(tmp_path_factory.mktemp("truth"))


@pytest.fixture(scope="module")
def result(case):
    return process_job(case.job_dir)


def copy_job(case, tmp_path: Path) -> Path:
    """A private copy of the job folder, without its runs."""
    target = tmp_path / "job"
    shutil.copytree(case.job_dir, target, ignore=shutil.ignore_patterns("runs"))
    return target


def test_merge_recovers_the_station_depths(case, result):
    st = result.stations
    still = np.isfinite(case.md)
    assert np.allclose(st["md_m"][still], case.md[still], atol=0.01)
    assert np.all(st["speed_m_s"][still] <= 0.01)
    assert list(st["leg"][still]) == [case.leg[k] for k in np.flatnonzero(still)]
    assert not any("moving" in f for f in st["flags"][still])


def test_moving_failed_and_surface_records_are_flagged_and_left_out(case, result):
    st = result.stations
    flags = [set(f.split(";")) for f in st["flags"]]
    for k in np.flatnonzero(case.moving & ~case.surface):
        assert "moving" in flags[k]
    for k in np.flatnonzero(case.failed):
        assert {"no_angles", "no_raw"} <= flags[k]
    for k in np.flatnonzero(case.surface):
        assert "surface_check" in flags[k]
    assert not np.any(st["used"][case.moving | case.failed | case.surface])
    in_stations = np.isfinite(case.md) & (np.array(case.leg) == "in")
    assert np.array_equal(st["used"], in_stations)


def test_the_solved_survey_matches_the_truth(case, result):
    st = result.stations
    ok = np.isfinite(case.md)
    d_inc = st["inc_deg"][ok] - case.inc[ok]
    assert np.all(np.abs(d_inc) < 5 * st["sigma_inc_deg"][ok])
    tilted = ok & (case.inc >= 3.0)
    d_azi = (st["azi_deg"][tilted] - case.azi[tilted] + 180.0) % 360.0 - 180.0
    assert np.all(np.abs(d_azi) < 5 * st["sigma_azi_deg"][tilted])
    assert np.sqrt(np.mean(d_azi**2)) < 2 * np.mean(st["sigma_azi_deg"][tilted])
    # the difference columns compare with the module's own angles (truth ± 0.01° / 0.05°)
    assert np.all(np.abs(st["d_inc_deg"][ok]) < 0.05)
    assert np.all(np.abs(st["d_azi_deg"][tilted]) < 5 * st["sigma_azi_deg"][tilted] + 0.25)


def test_listing_follows_the_true_well(case, result):
    md = result.survey.md_m
    inc, azi = truth_angles(md)
    truth, _ = minimum_curvature(md, inc, azi, (0.0, 0.0, md[0]))
    listing = result.listing
    got = np.column_stack([listing["north_m"], listing["east_m"], listing["tvd_m"]])
    assert np.allclose(got[:, 2], truth[:, 2], atol=0.02)
    assert np.max(np.hypot(*(got[:, :2] - truth[:, :2]).T)) < 1.0
    assert np.array_equal(listing["md_m"], md)


def test_in_out_comparison_passes_at_matching_depths(result):
    summary = result.comparison
    # 7 pairs, each within tolerance and the differences as the noise predicts, but the
    # rule asks at least 10 (job.json qc.min_pairs): not a pass, and a warning says why
    assert summary["status"] == "too few pairs"
    assert summary["test"]["status"] == "pass"
    assert any("only 7 pairs, the rule asks at least 10" in n for n in result.notes)
    assert summary["pairs"] == 7 and summary["passed"] == 7
    assert summary["max_abs_d_inc_deg"] < 0.01
    pairs = np.genfromtxt(result.outputs["inout"], delimiter=",", names=True, dtype=None)
    assert sorted(pairs["md_out_m"]) == pytest.approx(np.arange(100.0, 701.0, 100.0))


def test_covariance_at_td_is_the_models(result):
    # the default model is the probe's own, derived from the job's calibration
    meta = json.loads((result.run_dir / "covariance.csv.meta.json").read_text())
    assert meta["model"].startswith("boretrace-fog-") and meta["tie_on"]["md_m"] == 0.0
    model = load_model(result.run_dir.parents[1] / "cal" / meta["model_file"])
    assert model.name == meta["model"]
    cov = position_covariance(result.survey, model, Site(LATITUDE, HEIGHT))
    assert np.allclose(result.covariance_td_m2, full_matrix(cov.nev[-1]), rtol=1e-12)
    assert np.all(np.linalg.eigvalsh(result.covariance_td_m2) > 0)
    run = json.loads(result.outputs["run"].read_text())
    assert np.allclose(run["covariance_td_nev_m2"], result.covariance_td_m2)


def test_exports_and_report_read_back(result):
    out = result.run_dir
    for name in ("GT-7.txt", "GT-7.csv", "GT-7.las", "GT-7.xlsx", "GT-7.xml"):
        assert (out / "exports" / name).stat().st_size > 0
    las = import_survey(out / "exports" / "GT-7.las", None, None).survey
    assert np.allclose(las.md_m, result.survey.md_m, atol=1e-6)
    assert np.allclose(las.azi_deg, result.survey.azi_deg, atol=1e-6)
    sheet = openpyxl.load_workbook(out / "exports" / "GT-7.xlsx")["Listing"]
    assert sheet.max_row == 2 + len(result.survey)
    page = (out / "report" / "index.html").read_text()
    assert page.count("<tr>") >= len(result.stations["seq"]) + len(result.survey)
    for png in ("plan.png", "section.png", "temperature.png", "inout.png", "uncertainty.png"):
        assert (out / "report" / png).read_bytes()[:4] == b"\x89PNG"
        assert f'src="{png}"' in page
    run = json.loads(result.outputs["run"].read_text())
    for rel, digest in run["outputs_sha256"].items():
        assert sha256_file(out / rel) == digest
        if rel.endswith((".txt", ".csv", ".las", ".xml", ".json", ".html")):
            assert "runs/." not in (out / rel).read_text()  # no trace of the hidden folder
    assert f"runs/{result.run_id}/listing.csv" in (out / "exports" / "GT-7.txt").read_text()


def test_reprocessing_keeps_every_run_and_same_inputs_give_same_results(case, result, tmp_path):
    job = copy_job(case, tmp_path)  # the same inputs, and the audit log of ``result``'s run
    cli = CliRunner().invoke(main, ["process", str(job)])
    assert cli.exit_code == 0, cli.output
    again = next((job / "runs").iterdir())
    assert f"wrote {again}" in cli.output and "in/out comparison: too few pairs" in cli.output
    for name in DETERMINISTIC:
        assert (result.run_dir / name).read_bytes() == (again / name).read_bytes()
    before = {p: p.read_bytes() for p in again.rglob("*") if p.is_file()}

    other = write_cal(tmp_path / "other.json", case.probe, NoiseSpec.quiet(), bias_shift=0.3)
    changed = process_job(job, cal=other)
    assert sorted(p.name for p in (job / "runs").iterdir()) == sorted([again.name, changed.run_id])
    assert again.name.split("-cal")[1] != changed.run_id.split("-cal")[1]
    assert {p: p.read_bytes() for p in again.rglob("*") if p.is_file()} == before
    assert (changed.run_dir / "cal.json").read_bytes() == other.read_bytes()
    assert not np.allclose(result.survey.azi_deg, changed.survey.azi_deg, atol=1e-3)

    runs = [e for e in read_audit(job) if e["command"] == "process"]
    assert [e["run_id"] for e in runs] == [result.run_id, again.name, changed.run_id]
    assert runs[0]["inputs_digest"] == runs[1]["inputs_digest"] != runs[2]["inputs_digest"]
    assert runs[0]["results_digest"] == runs[1]["results_digest"] != runs[2]["results_digest"]
    assert runs[2]["inputs"]["raw/records.bin"] == sha256_file(job / "raw" / "records.bin")


def test_without_clock_checks_a_fast_tool_clock_misplaces_every_window(tmp_path):
    case = build_job(tmp_path, offset_s=30.0, drift_ppm=0.0, clock_checks=0)
    with pytest.raises(InputError, match=r"0 good station.*'moving': 27") as err:
        process_job(case.job_dir)
    assert err.value.source.endswith("records.bin")
    assert not (case.job_dir / "runs").exists() or not any((case.job_dir / "runs").iterdir())
    # one clock check: the offset is corrected (the drift, none here, is left alone)
    job = update_job(case.job_dir, clock_checks=[ClockCheck(SET_UP, SET_UP + timedelta(0, 30))])
    clock = fit_clock(job.clock_checks)
    assert clock.checks == 1 and clock.offset_s == pytest.approx(-30.0)
    records = read_records(job.file("raw/records.bin"))
    merged = merge_depths(records, clock, read_depth_log(job.file("depth/depth_log.csv")))
    still = np.isfinite(case.md)
    assert np.allclose(merged.md_m[still], case.md[still], atol=0.01)
    assert not any("moving" in merged.flags[k] for k in np.flatnonzero(still))


def test_manual_depths_are_the_fallback(case, tmp_path):
    job = copy_job(case, tmp_path)
    still = np.flatnonzero(np.isfinite(case.md))
    write_table(job / "depth" / "manual.csv", {"record": still, "md_m": case.md[still] + 0.5})
    result = process_job(job, depth="manual")
    in_run = np.isfinite(case.md) & (np.array(case.leg) == "in")
    assert np.array_equal(result.survey.md_m, np.sort(case.md[in_run]) + 0.5)
    assert any("stillness not checked" in n for n in result.notes)
    for k in np.flatnonzero(case.moving):
        assert "no_depth" in result.stations["flags"][k]
    assert result.comparison["pairs"] == 7
