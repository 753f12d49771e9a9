"""The built-in OWSG gyro models against welleng's implementation, term by term.

The test well starts below surface (MD 15 m): there welleng and the ISCWSA Rev4
workbook treat the first station alike (a tie-on carrying no error). It has a
vertical section (singular forms), a build through 15° (GYRO-NS-CT's continuous-gyro
initialisation) and a course shorter than 10 m (XYM3E/XYM4E course-length factor).
Station 1 is slightly off vertical: welleng's Rev5 handling gives the tie-on's half
of the first course to station 1 when that station is vertical, which the ISCWSA
Rev4 workbook does not (see docs/uncertainty.md). welleng puts the first station at
TVD 0, so its TVD is passed in.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from boretrace.earth import Site
from boretrace.trajectory.mincurve import minimum_curvature
from boretrace.trajectory.survey import make_survey
from boretrace.uncertainty.model import load_model
from boretrace.uncertainty.propagate import full_matrix, position_covariance

we = pytest.importorskip("welleng")

LATITUDE = 52.0


def well():
    md = np.r_[15.0, 25.0, np.arange(60.0, 3001.0, 30.0), 3007.0, 3050.0]
    inc = np.clip((md - 300.0) / 25.0, 0.0, 70.0)
    azi = np.where(md > 300.0, 30.0 + (md - 300.0) / 40.0, 0.0) % 360.0
    inc[1], azi[1] = 0.3, 200.0
    return md, inc, azi


def welleng_terms(model: str):
    md, inc, azi = well()
    header = we.survey.SurveyHeader(latitude=LATITUDE, G=9.80665)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = we.survey.Survey(md=md, inc=inc, azi=azi, header=header, error_model=model)
    return s.err.errors.errors, s.cov_nev


@pytest.mark.parametrize("model", ["GYRO-NS", "GYRO-NS-CT"])
def test_gyro_model_matches_welleng_per_term(model):
    md, inc, azi = well()
    survey = make_survey("well", md, inc, azi, np.arange(len(md)) + 2, north_reference="true")
    pos, _ = minimum_curvature(md, inc, azi)
    # welleng takes the first station (MD 15 m) as the error-free tie-on: compare that way
    site = Site(LATITUDE, 0.0, 9.80665)
    ours = position_covariance(survey, load_model(model), site, tvd_m=pos[:, 2], tie_on=None)
    theirs, total = welleng_terms(model)
    assert set(theirs) == set(ours.names)
    for k, name in enumerate(ours.names):
        ref = theirs[name].cov_NEV
        assert np.max(np.abs(full_matrix(ours.per_term[k]) - ref)) <= 1e-10 * np.max(np.abs(ref)), (
            name
        )
    assert np.allclose(full_matrix(ours.nev), total, rtol=1e-10, atol=1e-12)
