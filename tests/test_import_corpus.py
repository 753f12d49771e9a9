"""The import corpus: real survey files that other tools wrote, from public repositories
(tests/data/corpus/, provenance and licences in tests/data/README.md and LICENSES.md).

Each file either imports with no options or is refused with one line that names what is
missing and the option that supplies it; nothing is written then. Where a file gives
positions, the trajectory computed from its own stations, tied on at its first station,
agrees with them to the file's rounding."""

from __future__ import annotations

import csv
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from boretrace.cli import main
from boretrace.importing import import_survey
from boretrace.trajectory import compute

CORPUS = Path(__file__).with_name("data") / "corpus"
MANIFEST = json.loads((CORPUS / "manifest.json").read_text(encoding="utf-8"))
BY_NAME = {e["file"]: e for e in MANIFEST}
OPTION = {"depth_unit": "--depth-unit", "dip_sign": "--dip-sign"}
SUPPLY = {"depth_unit": ["--depth-unit", "m"], "dip_sign": ["--dip-sign", "up"]}

NOT_LOCAL_OFFSETS = {
    "wellpathpy-well9-ft-md-m-grid.csv": "Northing/Easting are map coordinates (scale factor)",
    "wellpathpy-well10-ft-md-m-grid.csv": "Northing/Easting are map coordinates (scale factor)",
}
"""Files whose horizontal positions are grid coordinates: compared only in TVD until a
grid scale factor is applied (issue 11, still open)."""

INCONSISTENT = {
    "lasio-3.0-las30a-inclinometry-section.las": "lasio's LAS 3.0 example: its TVD column "
    "does not follow from its own angles (26.9 m apart by 700 m MD)",
}


def run(args: list[object]):
    result = CliRunner().invoke(main, [str(a) for a in args])
    assert "Traceback" not in result.output, result.output
    return result


def test_the_corpus_is_what_the_issue_asks():
    sources = {e["source_repo"] for e in MANIFEST}
    assert len(MANIFEST) >= 20 and len(sources) >= 8
    for entry in MANIFEST:
        assert (CORPUS / entry["file"]).is_file(), entry["file"]
        assert entry["licence"], entry["file"]


@pytest.mark.parametrize("entry", MANIFEST, ids=lambda e: e["file"])
def test_each_file_imports_as_it_comes_or_is_refused_clearly(entry, tmp_path):
    path = CORPUS / entry["file"]
    out = tmp_path / "out.csv"
    result = run(["import", path, "-o", out])
    if entry["expected"] == "imports":
        assert result.exit_code == 0, result.output
        assert out.exists()
        return
    assert result.exit_code == 2, result.output
    error = [line for line in result.output.splitlines() if line.startswith("error:")]
    assert len(error) == 1 and entry["file"] in error[0], result.output
    assert not out.exists()
    if entry["kind"] == "mining-collar":
        assert "--collar" in error[0], error[0]  # it belongs with its survey table
        return
    for need in entry["caller_must_supply"]:
        assert OPTION[need] in error[0] or need == "dip_sign", error[0]


@pytest.mark.parametrize(
    "entry",
    [e for e in MANIFEST if e["caller_must_supply"] and e["kind"] != "mining-collar"],
    ids=lambda e: e["file"],
)
def test_refused_files_import_once_the_user_says_what_they_lack(entry, tmp_path):
    extra: list[str] = []
    for need in entry["caller_must_supply"]:
        extra += SUPPLY[need]
    pair = entry.get("pair")
    if entry["kind"] == "mining-survey" and pair:
        extra += ["--collar", str(CORPUS / pair)]
    result = run(["import", CORPUS / entry["file"], *extra, "-o", tmp_path / "out"])
    assert result.exit_code == 0, result.output


def _checked(entry: dict) -> bool:
    return (
        entry["expected"] == "imports"
        and bool(entry.get("positions"))
        and entry["file"] not in INCONSISTENT
    )


@pytest.mark.parametrize("entry", [e for e in MANIFEST if _checked(e)], ids=lambda e: e["file"])
def test_positions_agree_with_the_files_own(entry):
    imported = import_survey(CORPUS / entry["file"])
    north = imported.north_reference if imported.north_reference != "unknown" else "true"
    survey = replace(imported.survey, north_reference=north)
    rows = entry["positions"]
    unit = entry["positions_unit"].lower()
    to_m = 0.3048 if "ft" in unit.split(",")[0] else 1.0  # MD and TVD
    first = rows[0]
    tie = compute.TieOn(float(survey.md_m[0]), first["tvd"] * to_m, 0.0, 0.0)
    listing = compute.interpolated_rows(
        survey, tie, compute.frame(north, north, None), [r["md"] * to_m for r in rows]
    )
    want_tvd = np.array([r["tvd"] for r in rows]) * to_m
    # the file's rounding (0.01 of its unit) on each station, accumulated along the well
    tol = 0.05 + 2e-5 * np.asarray(listing.md_m)
    assert np.all(np.abs(listing.pos_ned_m[:, 2] - want_tvd) <= tol + 0.01 * to_m)
    if entry["file"] in NOT_LOCAL_OFFSETS:
        return
    for axis, key in ((0, "north"), (1, "east")):
        want = (np.array([r[key] for r in rows]) - first[key]) * to_m
        assert np.all(np.abs(listing.pos_ned_m[:, axis] - want) <= tol), key


def test_the_surface_tie_on_is_the_usual_rule_on_a_report_that_starts_deeper(tmp_path):
    """wellpathpy's report lists MD 0 at 0,0,0 and then its first survey at 76.29 m with
    0.59 m north, 0.07 m east: minimum curvature from a vertical station at the surface.
    The same survey without its MD 0 row, tied on with --tie-on surface, gives those."""
    entry = BY_NAME["wellpathpy-deviation-md-inc-azi.csv"]
    survey = tmp_path / "survey.csv"
    assert run(["import", CORPUS / entry["file"], "--north", "true", "-o", survey]).exit_code == 0
    listing = tmp_path / "listing.csv"
    result = run(["trajectory", survey, "--tie-on", "surface", "-o", listing])
    assert result.exit_code == 0, result.output
    row = next(r for r in csv.DictReader(listing.open()) if float(r["md_m"]) > 0)
    assert float(row["md_m"]) == pytest.approx(76.29)
    assert float(row["north_m"]) == pytest.approx(0.59, abs=0.005)
    assert float(row["east_m"]) == pytest.approx(0.07, abs=0.005)
    meta = json.loads(listing.with_name(listing.name + ".meta.json").read_text())
    assert meta["tie_on"]["rule"].startswith("surface")


@pytest.mark.parametrize("name", sorted(NOT_LOCAL_OFFSETS))
def test_grid_coordinates_agree_once_the_scale_factor_is_applied(name, tmp_path):
    """wellpathpy's well 9 and 10 give Northing/Easting in a projected grid: their offsets
    are the survey's times the grid scale factor (0.999753 there, the same for every
    station), which --scale-factor applies to a grid listing."""
    entry = BY_NAME[name]
    survey = tmp_path / "survey.csv"
    assert run(["import", CORPUS / name, "-o", survey]).exit_code == 0
    listing = tmp_path / "listing.csv"
    args = ["trajectory", survey, "--north", "grid", "--scale-factor", "0.99975273", "-o", listing]
    result = run(args)
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(listing.open()))
    first = entry["positions"][0]
    for want in entry["positions"][1:]:
        md_m = want["md"] * 0.3048
        row = min(rows, key=lambda r: abs(float(r["md_m"]) - md_m))
        assert float(row["md_m"]) == pytest.approx(md_m, abs=1e-3)
        assert float(row["north_m"]) == pytest.approx(want["north"] - first["north"], abs=0.01)
        assert float(row["east_m"]) == pytest.approx(want["east"] - first["east"], abs=0.01)
    bad = run(["trajectory", survey, "--scale-factor", "0.9997", "-o", listing])
    assert bad.exit_code == 2 and "--north grid" in bad.output


def test_a_grid_survey_listed_in_true_north_names_every_way_out(tmp_path):
    survey = tmp_path / "survey.csv"
    assert (
        run(["import", CORPUS / "wellpathpy-well9-ft-md-m-grid.csv", "-o", survey]).exit_code == 0
    )
    result = run(["trajectory", survey, "-o", tmp_path / "l.csv"])
    assert result.exit_code == 2
    assert "--crs" in result.output and "--convergence DEG" in result.output
    assert "--north grid" in result.output
    result = run(["trajectory", survey, "--convergence", "1.5", "-o", tmp_path / "l.csv"])
    assert result.exit_code == 0, result.output
    first = next(csv.DictReader((tmp_path / "l.csv").open()))
    assert first["azi_ref"] == "true_north"


def test_uncertainty_takes_a_grid_survey_with_its_convergence(tmp_path):
    survey = tmp_path / "survey.csv"
    assert (
        run(["import", CORPUS / "wellpathpy-well9-ft-md-m-grid.csv", "-o", survey]).exit_code == 0
    )
    cov = tmp_path / "cov.csv"
    base = ["uncertainty", survey, "--model", "boretrace-fog", "--latitude", "60"]
    refused = run([*base, "-o", cov])
    assert refused.exit_code == 2 and "--convergence DEG" in refused.output and not cov.exists()
    assert run([*base, "--convergence", "1.2", "-o", cov]).exit_code == 0
    unknown = tmp_path / "unknown.csv"
    assert (
        run(["import", CORPUS / "wellpathpy-deviation-md-inc-azi.csv", "-o", unknown]).exit_code
        == 0
    )
    refused = run(["uncertainty", unknown, "--model", "GYRO-NS", "--latitude", "60", "-o", cov])
    assert refused.exit_code == 2 and "--survey-north" in refused.output


@pytest.mark.parametrize(
    "name", ["wellpathpy-deviation-md-inc-azi.csv", "wellpathpy-well9-ft-md-m-grid.csv"]
)
def test_a_peer_reading_the_same_file_gets_the_same_positions(name):
    """wellpathpy reads these files itself (its read_csv takes the first three columns):
    its minimum-curvature positions from the first station equal ours from the import."""
    wellpathpy = pytest.importorskip("wellpathpy")
    md, inc, azi = wellpathpy.read_csv(str(CORPUS / name))
    peer = wellpathpy.deviation(md=md, inc=inc, azi=azi).minimum_curvature()
    imported = import_survey(CORPUS / name)
    scale = imported.survey.md_m[-1] / md[-1]  # the file's unit in metres (ft: 0.3048)
    north = "grid" if imported.north_reference == "grid" else "true"
    survey = replace(imported.survey, north_reference=north)
    tie = compute.TieOn(float(survey.md_m[0]), 0.0, 0.0, 0.0)
    ours = compute.station_rows(survey, tie, compute.frame(north, north, None)).pos_ned_m
    assert ours[:, 0] == pytest.approx(np.asarray(peer.northing) * scale, abs=1e-6)
    assert ours[:, 1] == pytest.approx(np.asarray(peer.easting) * scale, abs=1e-6)
    assert ours[:, 2] == pytest.approx(np.asarray(peer.depth) * scale, abs=1e-6)


def test_trajectory_and_uncertainty_read_the_files_import_reads(tmp_path):
    """Every command that reads a survey takes what `boretrace import` takes."""
    las = CORPUS / "incline3d-gir1-las2.0-cp1251-zenit.las"
    listing = tmp_path / "l.csv"
    result = run(["trajectory", las, "--survey-north", "true", "-o", listing])
    assert result.exit_code == 0, result.output
    cov = tmp_path / "cov.csv"
    args = ["uncertainty", las, "--survey-north", "true", "--model", "boretrace-fog"]
    result = run([*args, "--latitude", "55", "-o", cov])
    assert result.exit_code == 0, result.output
    refused = run(["trajectory", las, "-o", listing])
    assert refused.exit_code == 2 and "--survey-north" in refused.output
