"""The first course: a survey starting below its tie-on is propagated from the tie-on.

The rule (issue: "the first course is lost"): ``uncertainty`` on stations 600…1200 m
equals, at every station, the same survey with a station 0,0,0 added in front; a
given tie-on station likewise, with its covariance added; one rule for the command,
the clearance wells and the database's definitive survey.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from boretrace.earth import Site
from boretrace.errors import InputError
from boretrace.trajectory.compute import TieOn
from boretrace.trajectory.survey import make_survey
from boretrace.uncertainty.model import load_model
from boretrace.uncertainty.propagate import (
    MagneticField,
    position_covariance,
    survey_error_vectors,
    with_tie_on,
)

SITE = Site(34.0, 100.0, 9.7965)
MODELS = ["GYRO-NS", "GYRO-NS-CT", "iscwsa-mwd-rev5", "boretrace-fog"]


def survey(md, inc, azi):
    md, inc, azi = (np.asarray(x, dtype=float) for x in (md, inc, azi))
    return make_survey("<t>", md, inc, azi, np.arange(len(md)) + 2, north_reference="true")


DEEP = survey([600.0, 900, 1200], [15.0, 20, 25], [40.0, 45, 50])
WITH_SURFACE = survey([0.0, 600, 900, 1200], [0.0, 15, 20, 25], [0.0, 40, 45, 50])


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("per_term", [True, False])
def test_first_course_equals_a_surface_station_in_front(name, per_term):
    model = load_model(name)
    field = MagneticField(55.0, 3.0, 50000.0) if model.magnetic else None
    deep = position_covariance(DEEP, model, SITE, field, per_term=per_term)
    full = position_covariance(WITH_SURFACE, model, SITE, field, per_term=per_term)
    assert np.all(deep.nev[0, :3] > 0.0)  # the first station is no longer error-free
    np.testing.assert_allclose(deep.nev, full.nev[1:], rtol=1e-12, atol=1e-12)
    if per_term:
        np.testing.assert_allclose(deep.per_term, full.per_term[:, 1:], rtol=1e-12, atol=1e-12)
    assert np.array_equal(deep.md_m, DEEP.md_m)


def test_first_course_with_survey_legs():
    model = load_model("boretrace-fog")
    legs = np.array([0, 1, 1])
    deep = position_covariance(DEEP, model, SITE, legs=legs, per_term=False)
    full = position_covariance(WITH_SURFACE, model, SITE, legs=np.r_[0, legs], per_term=False)
    np.testing.assert_allclose(deep.nev, full.nev[1:], rtol=1e-12, atol=1e-12)


def test_the_first_station_as_tie_on_keeps_the_old_rule():
    cov = position_covariance(DEEP, load_model("GYRO-NS"), SITE, tie_on=None)
    assert np.all(cov.nev[0] == 0.0)


def test_given_tie_on_station_and_covariance():
    model = load_model("GYRO-NS")
    tie = TieOn(300.0, 290.0, 12.0, 9.0, inc_deg=10.0, azi_deg=35.0)
    c6 = np.array([4.0, 5.0, 1.0, 0.5, 0.2, -0.1])
    cov = position_covariance(DEEP, model, SITE, tie_on=tie, tie_on_cov=c6)
    front = survey([300.0, 600, 900, 1200], [10.0, 15, 20, 25], [35.0, 40, 45, 50])
    _, tvd, added = with_tie_on(front, tie)  # the tie-on is front's first station
    assert not added and tvd[0] == 290.0
    ref = position_covariance(front, model, SITE, tie_on=None, tvd_m=tvd)
    np.testing.assert_allclose(cov.nev, ref.nev[1:] + c6, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(cov.tie_on_nev, c6)


def test_error_vectors_follow_the_same_rule():
    model = load_model("GYRO-NS")
    _, tvd, _ = with_tie_on(WITH_SURFACE, None)
    e, estar = survey_error_vectors(DEEP, model, SITE, tvd[1:])
    e_full, estar_full = survey_error_vectors(WITH_SURFACE, model, SITE, tvd)
    np.testing.assert_allclose(e, e_full[..., 1:], atol=1e-14)
    np.testing.assert_allclose(estar, estar_full[..., 1:], atol=1e-14)


def test_bad_tie_on_covariance_and_depth_are_refused():
    model = load_model("GYRO-NS")
    with pytest.raises(InputError, match="not positive semi-definite"):
        position_covariance(DEEP, model, SITE, tie_on_cov=np.array([1.0, 1, 1, 5, 0, 0]))
    with pytest.raises(InputError, match="below the first station"):
        position_covariance(DEEP, model, SITE, tie_on=TieOn(700.0, 650.0, 0.0, 0.0))


def run_cli(*args, cwd):
    cmd = [sys.executable, "-m", "boretrace", *map(str, args)]
    return subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=120)


def test_cli_first_course_tie_on_and_bad_input(tmp_path):
    (tmp_path / "s.csv").write_text("md_m,inc_deg,azi_deg\n600,15,40\n900,20,45\n1200,25,50\n")
    (tmp_path / "s0.csv").write_text(
        "md_m,inc_deg,azi_deg\n0,0,0\n600,15,40\n900,20,45\n1200,25,50\n"
    )
    common = ["--model", "GYRO-NS", "--latitude", "34"]
    assert run_cli("uncertainty", "s.csv", *common, "-o", "c.csv", cwd=tmp_path).returncode == 0
    assert run_cli("uncertainty", "s0.csv", *common, "-o", "c0.csv", cwd=tmp_path).returncode == 0
    deep = np.loadtxt(tmp_path / "c.csv", delimiter=",", skiprows=1)
    full = np.loadtxt(tmp_path / "c0.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(deep, full[1:], rtol=1e-12)
    meta = json.loads((tmp_path / "c.csv.meta.json").read_text())
    assert meta["tie_on"]["md_m"] == 0.0 and meta["tie_on"]["covariance_m2"] is None
    assert meta["model"] == "GYRO-NS" and meta["north_reference"] == "true"
    r = run_cli(
        "uncertainty", "s.csv", *common, "--tie-on", "300,10,35,290,12,9",
        "--tie-on-cov", "4,5,1,0.5,0.2,-0.1", "-o", "t.csv", cwd=tmp_path,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    meta = json.loads((tmp_path / "t.csv.meta.json").read_text())
    assert meta["tie_on"]["covariance_m2"]["ne"] == 0.5
    for bad, what in [
        (["--tie-on-cov", "1,1,1,5,0,0"], "not positive semi-definite"),
        (["--tie-on-cov", "1,2,3"], "six numbers"),
        (["--tie-on", "700,10,35,650,0,0"], "below the first station"),
    ]:
        r = run_cli("uncertainty", "s.csv", *common, *bad, "-o", "bad.csv", cwd=tmp_path)
        assert r.returncode == 2 and what in r.stderr and "--tie-on" in r.stderr, r.stderr
        assert "Traceback" not in r.stderr
        assert not (tmp_path / "bad.csv").exists()
        assert not (tmp_path / "bad.csv.meta.json").exists()


def test_trajectory_listing_and_uncertainty_agree_from_a_tie_on_station(tmp_path):
    (tmp_path / "s.csv").write_text("md_m,inc_deg,azi_deg\n600,15,40\n900,20,45\n1200,25,50\n")
    tie = ["--tie-on", "300,10,35,290,12,9"]
    common = ["--model", "GYRO-NS", "--latitude", "34"]
    r = run_cli("uncertainty", "s.csv", *common, *tie, "-o", "c.csv", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = run_cli("trajectory", "s.csv", *common, *tie, "-o", "l.csv", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    cov = np.genfromtxt(tmp_path / "c.csv", delimiter=",", names=True)
    listing = np.genfromtxt(tmp_path / "l.csv", delimiter=",", names=True, dtype=None)
    for c in ("nn_m2", "ee_m2", "vv_m2", "ne_m2"):
        np.testing.assert_allclose(listing[c], cov[c], rtol=1e-12)
    meta = json.loads((tmp_path / "l.csv.meta.json").read_text())
    assert meta["covariance"]["tie_on"].startswith("tie-on station")
