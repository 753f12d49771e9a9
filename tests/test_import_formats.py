"""`boretrace import` on the shapes third-party files come in: survey reports with title
lines, units in the header, a units row or a label; US survey feet; ambiguous or
unstated columns and units (exit 2 naming the option); WITSML 1.4.1.1 and 2.0; mining
tables for many holes with either dip sign."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_import import rows_of, run

from boretrace.importing import import_survey
from boretrace.trajectory.survey import read_survey_csv
from boretrace.units import FOOT_M, US_SURVEY_FOOT_M, length_unit, split_header


def test_units_as_files_spell_them():
    assert US_SURVEY_FOOT_M == pytest.approx(0.3048006096, abs=1e-10)
    assert FOOT_M == 0.3048
    for text, unit in [
        ("m", "m"),
        ("M", "m"),
        ("metres", "m"),
        ("F", "ft"),
        ("FT", "ft"),
        ("feet", "ft"),
        ("ftUS", "usft"),
        ("US ft", "usft"),
        ("usft", "usft"),
    ]:
        assert length_unit(text) == unit, text
    assert length_unit("deg") is None
    for cell, expected in [
        ("MD[m]", ("MD", "m")),
        ("MD (ft)", ("MD", "ft")),
        ("Measured Depth ( ft )", ("Measured Depth", "ft")),
        ("Inc[deg]", ("Inc", "deg")),
        ("md_m", ("md", "m")),
        ("AZI", ("AZI", None)),
    ]:
        assert split_header(cell) == expected, cell


REPORT = """ACME Directional Services - Definitive Survey Report
Well: Example-1
Date: 2024-03-01
North Reference: Grid North
Depth units: ft

Measured Depth ( ft ),Inclination (deg),Azimuth (deg),TVD (ft),N/S (ft),E/W (ft)
0.00,0.00,0.00,0.00,0.00,0.00
100.00,1.50,45.00,99.99,0.93,0.93
200.00,3.00,45.00,199.92,3.70,3.70
300.00,4.50,45.00,299.66,8.33,8.33
End of report
"""


def test_a_survey_report_with_title_lines_and_a_footer(tmp_path):
    path = tmp_path / "report.csv"
    path.write_text(REPORT)
    out = tmp_path / "survey.csv"
    result = run(["import", path, "-o", out])
    assert "4 stations, depths in ft, azimuths from grid north" in result.output
    survey = read_survey_csv(out)
    assert survey.md_m == pytest.approx(np.array([0, 100, 200, 300]) * FOOT_M)
    assert survey.north_reference == "grid"
    imported = import_survey(path)
    assert imported.positions["tvd"][-1] == pytest.approx(299.66 * FOOT_M)


def test_an_aligned_text_table_with_a_units_row(tmp_path):
    path = tmp_path / "listing.txt"
    path.write_text(
        "Survey listing, well B-2\n\n   MD      INCL    AZIM\n  (usft)  (deg)   (deg)\n"
        "-------------------------\n   0.0     0.00    0.00\n  500.0    2.00   90.00\n"
        " 1000.0    4.00   90.00\n"
    )
    imported = import_survey(path)
    assert imported.depth_unit == "usft"
    assert imported.survey.md_m[-1] == pytest.approx(1000 * US_SURVEY_FOOT_M)
    assert imported.north_reference == "unknown"


def test_an_unstated_depth_unit_names_the_option_and_writes_nothing(tmp_path):
    path = tmp_path / "bare.csv"
    path.write_text("Depth,Inc,Azi\n0,0,0\n100,1,10\n")
    out = tmp_path / "s.csv"
    result = run(["import", path, "-o", out], code=2)
    assert "bare.csv:1: field 'Depth': the depth unit is not stated" in result.output
    assert "--depth-unit m|ft|usft" in result.output
    assert not out.exists()
    run(["import", path, "--depth-unit", "m", "--north", "true", "-o", out])
    assert read_survey_csv(out).north_reference == "true"


def test_ambiguous_or_missing_columns_name_the_candidates(tmp_path):
    path = tmp_path / "two.csv"
    path.write_text("MD[m],INC,Azimuth (true),Azimuth (grid)\n0,0,0,1\n100,1,10,11\n")
    result = run(["import", path, "-o", tmp_path / "s.csv"], code=2)
    assert "several columns could be azi: Azimuth (true), Azimuth (grid)" in result.output
    assert "--columns azi=NAME" in result.output
    run(["import", path, "--columns", "azi=Azimuth (grid)", "-o", tmp_path / "s.csv"])
    assert read_survey_csv(tmp_path / "s.csv").azi_deg[-1] == pytest.approx(11)
    odd = tmp_path / "odd.csv"
    odd.write_text("Station,Depth_along,Tilt,Bearing\n1,0,0,0\n2,100,1,10\n")
    result = run(["import", odd, "-o", tmp_path / "s.csv"], code=2)
    assert "no header row naming md/inc/azi" in result.output
    assert "Station, Depth_along, Tilt, Bearing" in result.output
    run(
        [
            "import",
            odd,
            "--columns",
            "md=Depth_along,inc=Tilt",
            "--depth-unit",
            "m",
            "-o",
            tmp_path / "s.csv",
        ]
    )


def test_a_unit_the_file_states_beats_no_option_and_conflicts_are_refused(tmp_path):
    path = tmp_path / "ft.csv"
    path.write_text("MD (ft),INC,AZI\n0,0,0\n100,1,10\n")
    result = run(["import", path, "--depth-unit", "m", "-o", tmp_path / "s.csv"], code=2)
    assert "the file states depths in ft, --depth-unit says m" in result.output


WITSML_141 = """<?xml version="1.0" encoding="UTF-8"?>
<trajectorys xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">
 <trajectory uidWell="W1" uidWellbore="B1" uid="T1">
  <nameWell>Example Well</nameWell><nameWellbore>Example Wellbore</nameWellbore>
  <name>Definitive</name><aziRef>grid north</aziRef>
  <trajectoryStation uid="s0"><typeTrajStation>tie in point</typeTrajStation>
   <md uom="ft">0</md><tvd uom="ft">0</tvd><incl uom="dega">0</incl><azi uom="dega">0</azi>
   <dispNs uom="ft">0</dispNs><dispEw uom="ft">0</dispEw></trajectoryStation>
  <trajectoryStation uid="s1"><typeTrajStation>MWD</typeTrajStation>
   <md uom="ft">1000</md><tvd uom="ft">999.5</tvd><incl uom="dega">3</incl>
   <azi uom="dega">120</azi><dispNs uom="ft">-13.1</dispNs><dispEw uom="ft">22.7</dispEw>
  </trajectoryStation>
  <trajectoryStation uid="s2"><typeTrajStation>MWD</typeTrajStation>
   <md uom="ft">2000</md><incl uom="rad">0.10471975511965977</incl><azi uom="dega">121</azi>
  </trajectoryStation>
 </trajectory>
</trajectorys>
"""

WITSML_20 = """<?xml version="1.0" encoding="utf-8"?>
<Trajectory xmlns="http://www.energistics.org/energyml/data/witsmlv2" uuid="x" schemaVersion="2.0">
 <AziRef>true north</AziRef>
 <TrajectoryStation uid="a"><TypeTrajStation>tie in point</TypeTrajStation>
  <Md uom="m" datum="KB">0</Md><Incl uom="dega">0</Incl><Azi uom="dega">0</Azi></TrajectoryStation>
 <TrajectoryStation uid="b"><TypeTrajStation>gyro</TypeTrajStation>
  <Md uom="m" datum="KB">500</Md><Incl uom="dega">10</Incl><Azi uom="dega">200</Azi>
 </TrajectoryStation>
</Trajectory>
"""


def test_witsml_141_and_20_trajectories(tmp_path):
    a = tmp_path / "traj141.xml"
    a.write_text(WITSML_141)
    imported = import_survey(a)
    assert imported.north_reference == "grid"
    assert imported.survey.md_m == pytest.approx(np.array([0, 1000, 2000]) * FOOT_M)
    assert imported.survey.inc_deg[-1] == pytest.approx(6.0)  # 0.1047 rad
    assert imported.names == {"well": "Example Well", "wellbore": "Example Wellbore"}
    assert any("tie-on station at MD 0 ft" in n for n in imported.notes)
    b = tmp_path / "traj20.xml"
    b.write_text(WITSML_20)
    imported = import_survey(b)
    assert imported.north_reference == "true"
    assert imported.survey.azi_deg[-1] == pytest.approx(200)
    bad = tmp_path / "bad.xml"
    bad.write_text(WITSML_141.replace('<md uom="ft">1000</md>', '<md uom="furlong">1000</md>'))
    result = run(["import", bad, "-o", tmp_path / "s.csv"], code=2)
    assert "trajectoryStation[1]/md" in result.output and "furlong" in result.output


MINING = """HOLEID,DEPTH,DIP,AZIMUTH
DD001,0,-60,90
DD001,50,-59,91
DD001,100,-58,92
DD002,0,-90,90000
DD002,30,-89,0
DD002,60,90000,0
DD002,90,-88,5
"""


def test_mining_tables_for_many_holes(tmp_path):
    survey = tmp_path / "survey.csv"
    survey.write_text(MINING)
    collar = tmp_path / "collar.csv"
    collar.write_text("HOLEID,X,Y,Z\nDD001,500100,6000200,350\nDD002,500300,6000100,352\n")
    out = tmp_path / "holes"
    result = run(
        ["import", survey, "--format", "mining", "--depth-unit", "m", "--collar", collar, "-o", out]
    )
    assert "2 holes" in result.output
    assert "taken as pointing down" in result.output
    one = read_survey_csv(out / "DD001.csv")
    assert one.inc_deg == pytest.approx([30, 31, 32])  # dip -60 down -> 30 deg from vertical
    two = read_survey_csv(out / "DD002.csv")
    assert len(two) == 3  # the 90000 sentinel row is no data
    assert rows_of(out / "collars.csv")[1]["easting_m"] == "500300.000"
    mixed = tmp_path / "mixed.csv"
    mixed.write_text(MINING.replace("DD001,100,-58,92", "DD001,100,58,92"))
    result = run(["import", mixed, "--format", "mining", "--depth-unit", "m", "-o", out], code=2)
    assert "give --dip-sign down|up" in result.output
    run(
        [
            "import",
            mixed,
            "--format",
            "mining",
            "--depth-unit",
            "m",
            "--dip-sign",
            "up",
            "--hole",
            "DD002",
            "-o",
            tmp_path / "only",
        ]
    )
    assert [p.name for p in (tmp_path / "only").iterdir()] == ["DD002.csv"]


LAS3 = Path(__file__).with_name("data") / "las3_survey.las"

LAS12_UPWARD = """~VERSION INFORMATION
 VERS.                 1.20:   CWLS LOG ASCII STANDARD -VERSION 1.20
 WRAP.                  NO:   ONE LINE PER DEPTH STEP
~WELL INFORMATION BLOCK
#MNEM.UNIT       DATA TYPE    INFORMATION
 STRT.FT           300.0000:
 STOP.FT             0.0000:
 STEP.FT          -100.0000:
 NULL.             -999.2500:
 WELL.          UPWARD #1:   WELL
~CURVE INFORMATION BLOCK
 DEPT.FT                  :   1  DEPTH
 GR  .GAPI                :   2  GAMMA RAY
 DEVI.DEG                 :   3  HOLE DEVIATION
 HAZI.DEG                 :   4  HOLE AZIMUTH
~A  DEPTH     GR      DEVI     HAZI
  300.000   55.0    4.500   45.000
  200.000   60.0    3.000   45.000
  100.000 -999.25   1.500   45.000
    0.000   70.0    0.000    0.000
"""


def test_las_30_and_an_upward_las_12_log(tmp_path):
    imported = import_survey(LAS3)
    assert imported.survey.inc_deg == pytest.approx([0, 2, 4])
    assert imported.north_reference == "grid"
    path = tmp_path / "upward.las"
    path.write_text(LAS12_UPWARD)
    out = tmp_path / "s.csv"
    result = run(["import", path, "-o", out])
    assert "recorded upward: stations put in MD order" in result.output
    survey = read_survey_csv(out)
    assert survey.md_m == pytest.approx(np.array([0, 100, 200, 300]) * FOOT_M)
    assert survey.inc_deg == pytest.approx([0, 1.5, 3, 4.5])
    gr_only = tmp_path / "gr.las"
    gr_only.write_text(
        LAS12_UPWARD.replace("DEVI.DEG", "RHOB.G/C3").replace("HAZI.DEG", "NPHI.V/V")
    )
    result = run(["import", gr_only, "-o", out], code=2)
    assert "no survey curves: inc/azi missing (curves: DEPT, GR, RHOB, NPHI" in result.output
    assert "inc: INC, INCL, INCLINATION, DEVI, SDEV" in result.output


def test_a_folder_of_holes_desurveys_to_listings_and_one_table(tmp_path):
    survey = tmp_path / "survey.csv"
    survey.write_text(MINING)
    collar = tmp_path / "collar.csv"
    collar.write_text("HOLEID,X,Y,Z\nDD001,500100,6000200,350\nDD002,500300,6000100,352\n")
    holes = tmp_path / "holes"
    run(
        [
            "import",
            survey,
            "--format",
            "mining",
            "--depth-unit",
            "m",
            "--north",
            "grid",
            "--collar",
            collar,
            "-o",
            holes,
        ]
    )
    out = tmp_path / "listings"
    result = run(["trajectory", holes, "--survey-north", "true", "-o", out], code=2)
    assert "--survey-north says true" in result.output
    run(
        [
            "import",
            survey,
            "--format",
            "mining",
            "--depth-unit",
            "m",
            "--collar",
            collar,
            "-o",
            tmp_path / "holes2",
        ]
    )
    result = run(["trajectory", tmp_path / "holes2", "--survey-north", "true", "-o", out])
    assert "2 holes" in result.output
    rows = rows_of(out / "desurvey.csv")
    assert {r["hole"] for r in rows} == {"DD001", "DD002"}
    first = next(r for r in rows if r["hole"] == "DD001")
    assert float(first["x_m"]) == pytest.approx(500100) and float(first["z_m"]) == pytest.approx(
        350
    )
    last = [r for r in rows if r["hole"] == "DD001"][-1]
    assert float(last["z_m"]) < 350 - 80  # 100 m down a hole dipping about 60 deg
    assert (out / "DD001.csv").exists() and (out / "DD002.csv").exists()


def test_a_hole_with_one_survey_runs_straight_to_its_collar_length(tmp_path):
    survey = tmp_path / "survey.csv"
    survey.write_text("BHID,AT,AZ,DIP\nH1,0,90,-60\nH2,0,0,-90\nH2,50,0,-89\n")
    collar = tmp_path / "collar.csv"
    collar.write_text("BHID,XCOLLAR,YCOLLAR,ZCOLLAR,LENGTH\nH1,0,0,100,120\nH2,10,0,100,50\n")
    out = tmp_path / "holes"
    result = run(["import", survey, "--depth-unit", "m", "--collar", collar, "-o", out])
    assert "2 holes" in result.output
    h1 = read_survey_csv(out / "H1.csv")
    assert h1.md_m == pytest.approx([0, 120]) and h1.inc_deg == pytest.approx([30, 30])


def test_times_without_a_zone_need_the_global_timezone_option(tmp_path):
    path = tmp_path / "naive.csv"
    path.write_text(
        "md_m,inc_deg,azi_deg,time\n0,0,0,2026-03-01 08:00:00\n100,1,10,2026-03-01 08:10:00\n"
    )
    out = tmp_path / "s.csv"
    bad = run(["import", path, "-o", out], code=2)
    assert "naive.csv:2: field 'time': a time without a zone offset" in bad.output
    assert not out.exists()
    run(["--timezone", "Asia/Shanghai", "import", path, "-o", out])
    assert rows_of(out)[0]["time"] == "2026-03-01T00:00:00.000Z"
    bad = run(["--timezone", "+25:99x", "import", path, "-o", out], code=2)
    assert "--timezone" in bad.output
