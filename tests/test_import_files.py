"""Files that went wrong (issue 22): holes left out of a mining table are named with their
reason, sentinels are stated, text in a LAS data row is a clean error, and an inclined
hole survives a mining export and import with its coordinates under either tie-on."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_import import rows_of, run

CORPUS = Path(__file__).with_name("data") / "corpus"
BABBITT = CORPUS / "pygslib-babbitt-survey-dip-positive-90000.csv"
BABBITT_COLLAR = CORPUS / "pygslib-babbitt-collar.csv"


def _holes_in(path: Path) -> set[str]:
    lines = path.read_text().splitlines()[1:]
    return {line.split(",")[0] for line in lines if line.strip()}


def test_every_hole_left_out_of_a_mining_table_is_named_with_its_reason(tmp_path):
    out = tmp_path / "holes"
    result = run(
        ["import", BABBITT, "--dip-sign", "down", "--depth-unit", "ft", "--collar",
         BABBITT_COLLAR, "-o", out]
    )  # fmt: skip
    written = {p.stem for p in out.glob("*.csv")} - {"collars"}
    named = {
        line.split("hole ", 1)[1].split(" left out:")[0]
        for line in result.output.splitlines()
        if " left out: " in line
    }
    every = _holes_in(BABBITT)
    assert len(every) == 399
    assert written | named == every and not written & named
    assert len(named) == 72 and f"{len(written)} holes imported, 72 left out" in result.output
    # B1-006 has a survey at 0 and a 90000 depth: the reason says both
    line = next(x for x in result.output.splitlines() if "hole B1-006 left out" in x)
    assert "1 station(s) with data of 2 row(s)" in line and "AT 90000 is a no-data sentinel" in line
    assert "AT: 70 row(s) hold 90000, a no-data sentinel (first on line 13)" in result.output


@pytest.mark.parametrize("sentinel", ["90000", "-999", "9999"])
def test_sentinels_are_recognised_and_stated(tmp_path, sentinel):
    survey = tmp_path / "survey.csv"
    survey.write_text(
        "HOLEID,DEPTH,DIP,AZIMUTH\nA1,0,-60,90\nA1,50,-59,91\n"
        f"A1,100,{sentinel},92\nA1,150,-58,93\nB2,0,-90,0\nB2,{sentinel},-90,0\n"
    )
    out = tmp_path / "holes"
    result = run(["import", survey, "--format", "mining", "--depth-unit", "m", "-o", out])
    assert f"DIP: 1 row(s) hold {sentinel}, a no-data sentinel (first on line 4)" in result.output
    assert f"DEPTH: 1 row(s) hold {sentinel}" in result.output
    assert "hole B2 left out: 1 station(s) with data of 2 row(s)" in result.output
    assert len(rows_of(out / "A1.csv")) == 3


LAS_WITH_TEXT = """~VERSION INFORMATION
 VERS.                  2.0 :   CWLS LOG ASCII STANDARD -VERSION 2.0
 WRAP.                  NO  :   ONE LINE PER DEPTH STEP
~WELL INFORMATION
 STRT.M              0.0 :
 STOP.M            200.0 :
 STEP.M            100.0 :
 NULL.          -999.25 :
 WELL.           TEST    :  WELL
~CURVE INFORMATION
 DEPT.M                  :   1  DEPTH
 INC .DEG                :   2  Inclination
 AZI .DEG                :   3  Azimuth
~A
 0.0    0.0   0.0
 100.0  1.5   abc
 200.0  3.0   12.0
"""


def test_text_in_a_las_data_row_names_the_line_and_curve(tmp_path):
    las = tmp_path / "text.las"
    las.write_text(LAS_WITH_TEXT)
    out = tmp_path / "s.csv"
    result = run(["import", las, "-o", out], code=2)
    assert f"error: {las}:16: field 'AZI': not a number in a data row: 'abc'" in result.output
    assert not out.exists() and "internal error" not in result.output


INCLINED = "md_m,inc_deg,azi_deg\n150,6,40\n400,22,45\n700,38,52\n1000,45,55\n1300,44,58\n"


def _listing(tmp_path: Path) -> Path:
    survey = tmp_path / "survey.csv"
    survey.write_text(INCLINED)
    listing = tmp_path / "listing.csv"
    run(["trajectory", survey, "--north", "true", "-o", listing])
    return listing


def _coordinates(path: Path) -> np.ndarray:
    rows = [r for r in rows_of(path) if float(r["md_m"]) > 0]
    return np.array([[float(r[k]) for k in ("md_m", "north_m", "east_m", "tvd_m")] for r in rows])


@pytest.mark.parametrize("tie_on", ["arc", "collar-straight"])
def test_an_inclined_hole_round_trips_through_a_mining_export(tmp_path, tie_on):
    listing = _listing(tmp_path)
    exported = tmp_path / "hole.csv"
    result = run(
        ["export", listing, "-f", "mining", "--tie-on", tie_on, "--collar-easting", "500000",
         "--collar-northing", "4000000", "--collar-elevation", "300", "-o", exported]
    )  # fmt: skip
    assert f"tie-on {tie_on}" in result.output
    collar_csv = tmp_path / "hole_collar.csv"
    collar = rows_of(collar_csv)[0]
    assert collar["tie_on"] == tie_on
    offset = np.array([float(collar[f"tie_on_offset_{a}_m"]) for a in ("north", "east", "tvd")])
    holes = tmp_path / "holes"
    run(
        [
            "import",
            tmp_path / "hole_survey.csv",
            "--collar",
            collar_csv,
            "--north",
            "true",
            "-o",
            holes,
        ]
    )
    back = rows_of(holes / "collars.csv")[0]
    assert (float(back["easting_m"]), float(back["northing_m"])) == (500000.0, 4000000.0)
    again = tmp_path / "again.csv"
    # a mining tool desurveys from the collar: the arc's depth-0 row is a station of its
    # own; collar-straight runs the first survey straight from the collar (a known point)
    tie = [] if tie_on == "arc" else ["--tie-on", "0,0,0,0"]
    run(["trajectory", holes / "listing.csv", "--north", "true", *tie, "-o", again])
    want, got = _coordinates(listing), _coordinates(again)
    assert got[:, 0] == pytest.approx(want[:, 0])
    assert np.max(np.abs(got[:, 1:] - (want[:, 1:] + offset))) < 2e-3  # the tables' 0.001
    if tie_on == "arc":
        assert np.allclose(offset, 0.0)
    else:
        assert np.hypot(offset[0], offset[1]) > 1.0  # the straight run really differs
