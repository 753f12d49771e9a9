"""``boretrace trajectory`` end to end with CliRunner: the listing and its meta against
independent truth, grid north against projected geodesics, feet, interpolation, and each
bad input (exit 2, a one-line message naming file:line: field or the option, no output)."""

import csv
import json

import numpy as np
import pytest
from click.testing import CliRunner
from pyproj import CRS, Proj, Transformer
from welleng.utils import MinCurve

from boretrace.cli import main

SURVEY = """md_m,inc_deg,azi_deg,gtf_deg,time,temp_c
# a build-and-turn well
0,0,0,12,2026-01-01T00:00:00Z,20.0
150,3,40,15,2026-01-01T00:10:00Z,25.0
300,12,44,20,2026-01-01T00:20:00Z,30.0
600,35,55,22,2026-01-01T00:30:00Z,40.0
900,62,61,25,2026-01-01T00:40:00Z,52.0
1200,88,70,30,2026-01-01T00:50:00Z,61.0
1500,91,74,31,2026-01-01T01:00:00Z,66.0
"""

MD = np.array([0, 150, 300, 600, 900, 1200, 1500.0])
INC = np.array([0, 3, 12, 35, 62, 88, 91.0])
AZI = np.array([0, 40, 44, 55, 61, 70, 74.0])

COLUMNS_M = (
    "md_m,inc_deg,azi_deg,tvd_m,tvdss_m,north_m,east_m,dls_deg_30m,build_deg_30m,"
    "turn_deg_30m,vs_m,closure_m,closure_azi_deg"
).split(",")


def run(args, code=0):
    result = CliRunner().invoke(main, ["trajectory", *[str(a) for a in args]])
    assert result.exit_code == code, result.output + repr(result.exception)
    assert "Traceback" not in result.output
    return result


def read(path):
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    return {k: [r[k] for r in rows] for k in rows[0]}


def num(table, name):
    return np.array(table[name], dtype=float)


@pytest.fixture
def survey(tmp_path):
    path = tmp_path / "survey.csv"
    path.write_text(SURVEY)
    return path


def peer_positions(md=MD, inc=INC, azi=AZI):
    return MinCurve(md, np.radians(inc), np.radians(azi), frame="nev").poss


def test_help():
    assert "--vs-azimuth" in run(["--help"]).output


def test_listing_columns_values_and_meta(survey, tmp_path):
    out = tmp_path / "out" / "listing.csv"
    run([survey, "--datum-elevation", 250, "--tool", "FOG-1", "-o", out])
    table = read(out)
    assert list(table) == [*COLUMNS_M, "gtf_deg", "time", "temp_c", "azi_ref"]
    p = peer_positions()
    assert num(table, "north_m") == pytest.approx(p[:, 0], abs=1e-9)
    assert num(table, "east_m") == pytest.approx(p[:, 1], abs=1e-9)
    assert num(table, "tvd_m") == pytest.approx(p[:, 2], abs=1e-9)
    assert num(table, "tvdss_m") == pytest.approx(p[:, 2] - 250, abs=1e-9)
    closure = np.hypot(p[:, 0], p[:, 1])
    assert num(table, "closure_m") == pytest.approx(closure, abs=1e-9)
    azimuth_td = np.degrees(np.arctan2(p[-1, 1], p[-1, 0]))
    assert num(table, "vs_m")[-1] == pytest.approx(closure[-1], abs=1e-9)  # VS along closure at TD
    assert num(table, "build_deg_30m")[1:] == pytest.approx(np.diff(INC) / np.diff(MD) * 30)
    # the station at MD 0 is vertical: its azimuth is arbitrary, so no turn from it
    assert table["turn_deg_30m"][1] == ""
    turn = np.array(table["turn_deg_30m"][2:], dtype=float)
    assert turn == pytest.approx(np.diff(AZI)[1:] / np.diff(MD)[1:] * 30)
    assert table["time"][1] == "2026-01-01T00:10:00.000Z"
    assert set(table["azi_ref"]) == {"true_north"}
    meta = json.loads((tmp_path / "out" / "listing.csv.meta.json").read_text())
    assert meta["north_reference"] == "true" and meta["convergence_deg"] is None
    assert meta["vs_azimuth_deg"] == pytest.approx(azimuth_td)
    assert "closure" in meta["vs_azimuth_source"]
    assert meta["tie_on"] == {
        "md_m": 0.0,
        "tvd_m": 0.0,
        "north_m": 0.0,
        "east_m": 0.0,
        "inc_deg": 0.0,
        "azi_deg": 0.0,
        "rule": "surface: vertical at MD 0 on 0,0,0, minimum curvature to the first station",
    }
    assert meta["units"]["dls_deg_30m"] == "deg/30m" and meta["units"]["tvd_m"] == "m"
    assert meta["method"] == "minimum-curvature" and meta["tool"] == "FOG-1"
    assert meta["datum_elevation_m"] == 250 and meta["source"] == str(survey)
    for key in ("crs", "surface_location", "calibration"):
        assert meta[key] is None


def test_feet_tie_on_and_vs_azimuth(survey, tmp_path):
    out = tmp_path / "ft.csv"
    run([survey, "--units", "ft", "--tie-on", "-20,-18,5,7", "--vs-azimuth", 90, "-o", out])
    table = read(out)
    assert "md_ft" in table and "dls_deg_100ft" in table and "closure_ft" in table
    # above the first station the hole is straight along its direction (vertical): TVD + 20
    p = peer_positions() + np.array([5.0, 7.0, 2.0])
    assert num(table, "tvd_ft") * 0.3048 == pytest.approx(p[:, 2], abs=1e-9)
    assert num(table, "vs_ft") * 0.3048 == pytest.approx(p[:, 1], abs=1e-9)  # due east
    dls_30m = read_m_dls(survey, tmp_path)
    assert num(table, "dls_deg_100ft") == pytest.approx(dls_30m * 30.48 / 30.0)
    meta = json.loads((tmp_path / "ft.csv.meta.json").read_text())
    assert meta["units"]["md_ft"] == "ft" and meta["tie_on"]["md_m"] == -20.0


DEEP = [(120.0, 4.0, 30.0), (250.0, 9.0, 35.0), (400.0, 15.0, 41.0)]
"""A survey whose first station is deeper than MD 0 and already inclined."""


def deep_survey(tmp_path, north="true_north"):
    path = tmp_path / "deep.csv"
    rows = "".join(f"{md},{inc},{azi},{north}\n" for md, inc, azi in DEEP)
    path.write_text("md_m,inc_deg,azi_deg,azi_ref\n" + rows)
    return path


def test_default_tie_on_is_vertical_from_the_surface(tmp_path):
    """With no --tie-on, the hole is vertical at MD 0 on 0,0,0 and curves to the first
    station: the positions of welleng's minimum curvature over the survey with a vertical
    surface station put in front (the usual rule), not TVD = MD at the first station."""
    md, inc, azi = (np.array([0.0, *c]) for c in zip(*DEEP, strict=True))
    expected = peer_positions(md, inc, azi)[1:]
    for args in ([], ["--tie-on", "surface"]):
        out = tmp_path / f"deep{len(args)}.csv"
        run([deep_survey(tmp_path), *args, "-o", out])
        table = read(out)
        assert num(table, "md_m") == pytest.approx(md[1:])  # no row is added
        got = np.column_stack([num(table, k) for k in ("north_m", "east_m", "tvd_m")])
        assert got == pytest.approx(expected, abs=1e-9)
        # the old rule (TVD = MD, N = E = 0 at the first station) is 0.1 m off in TVD and
        # 4.2 m off horizontally here
        assert expected[0, 2] < 120.0 - 0.09 and np.hypot(*expected[0, :2]) > 4.1
        meta = json.loads(out.with_name(out.name + ".meta.json").read_text())
        assert meta["tie_on"]["rule"].startswith("surface")
    out = tmp_path / "old-rule.csv"
    run([deep_survey(tmp_path), "--tie-on", "120,120,0,0", "-o", out])
    assert num(read(out), "tvd_m")[0] == 120.0  # the old rule, still expressible


def test_full_tie_on_station_in_a_grid_listing(tmp_path):
    """A tie-on station MD,INC,AZI,TVD,N,E (azimuth in listing north): the minimum-curvature
    arc from it to the first station, with the survey turned by the convergence."""
    gamma = 1.5
    out = tmp_path / "grid.csv"
    tie = "100,3,28.5,99.9,1.0,2.0"  # grid azimuth 28.5 = true 30.0
    run(
        [
            deep_survey(tmp_path),
            "--north",
            "grid",
            "--convergence",
            gamma,
            "--tie-on",
            tie,
            "-o",
            out,
        ]
    )
    md = np.array([100.0, *(c[0] for c in DEEP)])
    inc = np.array([3.0, *(c[1] for c in DEEP)])
    azi_grid = np.array([28.5, *(c[2] - gamma for c in DEEP)])
    expected = peer_positions(md, inc, azi_grid)[1:] + np.array([1.0, 2.0, 99.9])
    table = read(out)
    got = np.column_stack([num(table, k) for k in ("north_m", "east_m", "tvd_m")])
    assert got == pytest.approx(expected, abs=1e-9)
    assert num(table, "azi_deg") == pytest.approx(azi_grid[1:])


def test_us_survey_feet_listing(survey, tmp_path):
    """--units usft: every length in US survey feet (1200/3937 m), rates per 100 usft."""
    out = tmp_path / "usft.csv"
    run([survey, "--units", "usft", "-o", out])
    table = read(out)
    usft = 1200.0 / 3937.0
    assert num(table, "tvd_usft") * usft == pytest.approx(peer_positions()[:, 2], abs=1e-9)
    assert num(table, "md_usft") * usft == pytest.approx(MD)
    dls_30m = read_m_dls(survey, tmp_path)
    assert num(table, "dls_deg_100usft") == pytest.approx(dls_30m * 100 * usft / 30.0)
    meta = json.loads((tmp_path / "usft.csv.meta.json").read_text())
    assert meta["units"]["md_usft"] == "usft"
    assert meta["units"]["dls_deg_100usft"] == "deg/100usft"


def read_m_dls(survey, tmp_path):
    out = tmp_path / "m.csv"
    run([survey, "-o", out])
    return num(read(out), "dls_deg_30m")


def test_grid_north_against_projected_geodesics(survey, tmp_path):
    """Step 1 m along a geodesic in the true closure direction at TD and project it: its grid
    bearing must be the listing's grid closure azimuth (1 m keeps the arc-to-chord
    correction, 9e-5° over the full 1.2 km, below 1e-7°)."""
    out = tmp_path / "grid.csv"
    crs = CRS("EPSG:32633")
    e0, n0 = 700000.0, 6650000.0
    location = ["--crs", "EPSG:32633", "--easting", e0, "--northing", n0]
    run([survey, *location, "--north", "grid", "-o", out])
    table = read(out)
    meta = json.loads((tmp_path / "grid.csv.meta.json").read_text())
    assert set(table["azi_ref"]) == {"grid_north"}
    run([survey, "-o", tmp_path / "true.csv"])
    true_table = read(tmp_path / "true.csv")
    lon0, lat0 = Transformer.from_crs(crs, crs.geodetic_crs, always_xy=True).transform(e0, n0)
    lon1, lat1, _ = crs.get_geod().fwd(lon0, lat0, float(true_table["closure_azi_deg"][-1]), 1.0)
    e1, n1 = Transformer.from_crs(crs.geodetic_crs, crs, always_xy=True).transform(lon1, lat1)
    assert float(table["closure_azi_deg"][-1]) == pytest.approx(
        np.degrees(np.arctan2(e1 - e0, n1 - n0)), abs=1e-6
    )
    gamma = meta["convergence_deg"]
    assert gamma > 0  # east of the central meridian (15°E)
    d = (num(table, "azi_deg") - (num(true_table, "azi_deg") - gamma) + 180) % 360 - 180
    assert np.abs(d).max() < 1e-9
    assert num(table, "tvd_m") == pytest.approx(num(true_table, "tvd_m"), abs=1e-12)
    # grid distances: the CRS point scale factor at the site (200 km east of 15°E: > 1)
    k = meta["scale_factor"]
    factors = Proj(crs).get_factors(lon0, lat0)
    assert k == pytest.approx(factors.meridional_scale, rel=1e-12) and 1.0 < k < 1.001
    assert num(table, "closure_m") == pytest.approx(k * num(true_table, "closure_m"), abs=1e-9)
    assert meta["crs"] == "EPSG:32633"
    assert meta["surface_location"]["easting"] == e0
    assert meta["surface_location"]["latitude"] == pytest.approx(lat0)


def test_grid_survey_listed_in_true_north(tmp_path):
    path = tmp_path / "grid_survey.csv"
    path.write_text("md_m,inc_deg,azi_deg,azi_ref\n0,0,0,grid_north\n300,20,10,grid_north\n")
    out = tmp_path / "l.csv"
    run([path, "--crs", "EPSG:32633", "--lat", 60, "--lon", 17, "-o", out])
    meta = json.loads((tmp_path / "l.csv.meta.json").read_text())
    assert float(read(out)["azi_deg"][-1]) == pytest.approx(10 + meta["convergence_deg"])
    assert meta["survey_north_reference"] == "grid"
    run([path, "--north", "grid", "-o", tmp_path / "g.csv"])  # no convergence needed
    assert float(read(tmp_path / "g.csv")["azi_deg"][-1]) == pytest.approx(10.0)


def test_interpolated_listing_on_the_arcs(survey, tmp_path):
    out = tmp_path / "step.csv"
    run([survey, "--step", 25, "-o", out])
    table = read(out)
    md = num(table, "md_m")
    assert md == pytest.approx(np.arange(0, 1501, 25.0))
    assert "gtf_deg" not in table  # station measurements are not carried to other MDs
    mc = MinCurve(MD, np.radians(INC), np.radians(AZI), frame="nev")
    pos, inc, _ = mc.interpolate(md, angles=True)
    assert num(table, "tvd_m") == pytest.approx(pos[:, 2], abs=1e-9)
    assert num(table, "inc_deg") == pytest.approx(np.degrees(inc), abs=1e-9)

    run([survey, "--at-md", "10,777.5", "--stations", "-o", out])
    assert num(read(out), "md_m") == pytest.approx(np.sort([10, 777.5, *MD]))
    mds = tmp_path / "mds.csv"
    mds.write_text("md_m\n5\n1499\n")
    run([survey, "--at-md", mds, "-o", out])
    assert num(read(out), "md_m") == pytest.approx([5, 1499])


def test_every_crossing_of_a_tvd(tmp_path):
    path = tmp_path / "hump.csv"
    rows = [(0, 0, 0), (300, 30, 80), (600, 85, 80), (700, 100, 80)]
    rows += [(800, 100, 80), (900, 85, 80), (1100, 60, 80)]
    path.write_text("md_m,inc_deg,azi_deg\n" + "".join(f"{a},{b},{c}\n" for a, b, c in rows))
    md, inc, azi = (np.array(c, dtype=float) for c in zip(*rows, strict=True))
    mc = MinCurve(md, np.radians(inc), np.radians(azi), frame="nev")
    target = mc.poss[4, 2] + 2.0  # between the top of the hump and its far side
    want = mc.interpolate_tvd(target)
    assert len(want) == 3
    out = tmp_path / "tvd.csv"
    run([path, "--at-tvd", target, "-o", out])
    table = read(out)
    assert num(table, "md_m") == pytest.approx(want, abs=1e-6)
    assert num(table, "tvd_m") == pytest.approx(target, abs=1e-9)


def test_every_method_runs(survey, tmp_path):
    for method in ("radius-of-curvature", "balanced-tangential", "average-angle", "tangential"):
        out = tmp_path / f"{method}.csv"
        run([survey, "--method", method, "-o", out])
        assert json.loads((tmp_path / f"{method}.csv.meta.json").read_text())["method"] == method


BAD_SURVEYS = [
    ("md_m,inc_deg,azi_deg\n0,0,0\n100,5,30\n90,7,30\n", ":4: field 'md_m'", "must increase"),
    ("md_m,inc_deg,azi_deg\n0,0,0\n100,181,30\n", ":3: field 'inc_deg'", "0-180"),
    ("md_m,inc_deg,azi_deg\n0,0,0\n100,5,361\n", ":3: field 'azi_deg'", "0-360"),
    ("md_m,inc_deg,azi_deg\n0,0,0\n100,nan,30\n", ":3: field 'inc_deg'", "number"),
    ("md_m,inc_deg\n0,0\n", ":1: field 'azi_deg'", "missing column"),
    ("md_m,inc_deg,azi_deg,azi_ref\n0,0,0,true_north\n9,1,1,grid_north\n", ":3: field 'azi_ref'",
     "changes"),
]  # fmt: skip


@pytest.mark.parametrize(("text", "where", "what"), BAD_SURVEYS)
def test_bad_survey_exits_2_naming_file_line_field(tmp_path, text, where, what):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    out = tmp_path / "listing.csv"
    result = run([path, "-o", out], code=2)
    line = result.output.strip()
    assert "\n" not in line and f"{path}{where}" in line and what in line
    assert not out.exists() and not (tmp_path / "listing.csv.meta.json").exists()


BAD_OPTIONS = [
    (["--method", "spline"], "--method"),
    (["--tie-on", "1,2,3"], "--tie-on"),
    (["--tie-on", "1,2,x,4"], "--tie-on"),
    (["--tie-on", "10,0,0,0"], "--tie-on"),  # below the first station
    (["--crs", "EPSG:99999", "--lat", "60", "--lon", "17"], "--crs"),
    (["--crs", "EPSG:4326", "--lat", "60", "--lon", "17"], "--crs"),
    (["--crs", "EPSG:32633"], "--crs"),
    (["--crs", "EPSG:32633", "--lat", "60", "--lon", "100"], "--lat"),
    (["--easting", "1", "--northing", "2"], "--easting"),
    (["--lat", "60"], "--lat"),
    (["--north", "grid"], "--north"),
    (["--north", "magnetic"], "--north"),
    (["--units", "yd"], "--units"),
    (["--step", "0"], "--step"),
    (["--step", "1e-9"], "--step"),
    (["--at-md", "-5"], "--at-md"),
    (["--at-md", "ten"], "--at-md"),
    (["--at-tvd", "5000"], "--at-tvd"),
    (["--step", "10", "--method", "tangential"], "--method"),
    (["--vs-azimuth", "nan"], "--vs-azimuth"),
    (["--stations"], "--stations"),
]


@pytest.mark.parametrize(("args", "option"), BAD_OPTIONS)
def test_bad_option_exits_2_naming_the_option(survey, tmp_path, args, option):
    out = tmp_path / "listing.csv"
    result = run([survey, *args, "-o", out], code=2)
    line = result.output.strip()
    assert "\n" not in line and line.startswith(f"error: {option}:")
    assert not out.exists() and not (tmp_path / "listing.csv.meta.json").exists()


def test_bad_md_file_names_its_line(survey, tmp_path):
    mds = tmp_path / "mds.csv"
    mds.write_text("md_m\n5\nabc\n")
    result = run([survey, "--at-md", mds, "-o", tmp_path / "l.csv"], code=2)
    assert f"{mds}:3: field 'md_m'" in result.output


def test_missing_survey_file(tmp_path):
    result = run([tmp_path / "nope.csv", "-o", tmp_path / "l.csv"], code=2)
    assert "file not found" in result.output


def invoke(args, code=0):
    result = CliRunner().invoke(main, [str(a) for a in args])
    assert result.exit_code == code, result.output + repr(result.exception)
    assert "Traceback" not in result.output
    return result


def test_positions_to_survey_round_trip(survey, tmp_path):
    listing = tmp_path / "listing.csv"
    run([survey, "--tie-on", "0,0,10,20", "-o", listing])
    back = tmp_path / "back.csv"
    invoke(["positions-to-survey", listing, "--first", "0,0", "-o", back])
    table = read(back)
    assert num(table, "md_m") == pytest.approx(MD, abs=1e-9)
    assert num(table, "inc_deg") == pytest.approx(INC, abs=1e-9)
    assert num(table, "azi_deg")[1:] == pytest.approx(AZI[1:], abs=1e-9)
    assert set(table["azi_ref"]) == {"true_north"}
    invoke(["positions-to-survey", "--help"])


def test_positions_to_survey_bad_input(tmp_path):
    path = tmp_path / "pos.csv"
    path.write_text("north_m,east_m,tvd_m\n0,0,0\n1,1,5\n1,1,5\n")
    out = tmp_path / "s.csv"
    result = invoke(["positions-to-survey", path, "-o", out], code=2)
    assert f"{path}:4: field 'north_m'" in result.output and not out.exists()
    result = invoke(["positions-to-survey", path, "--first", "200,0", "-o", out], code=2)
    assert result.output.startswith("error: --first:") and not out.exists()
    path.write_text("north_m,east_m\n0,0\n")
    result = invoke(["positions-to-survey", path, "-o", out], code=2)
    assert "field 'tvd_m'" in result.output and not out.exists()
