"""The probe's ellipse against Monte Carlo: a small version of bench/coverage.py.

Complete virtual survey runs of one well (sensor errors through the survey solver,
the other terms by their definitions) must land inside the predicted 95 % ellipsoid
95 % of the time, with mean squared Mahalanobis distance 3; a model whose covariance is
too small must fail the same check.
"""

from __future__ import annotations

import importlib.util
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from boretrace.earth import Site
from boretrace.sim.well import Profile, make_well

BENCH = Path(__file__).resolve().parents[1] / "bench" / "coverage.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_coverage", BENCH)
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench_coverage"] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def setup(bench):
    site = Site(34.0, 450.0)
    well = make_well(Profile.random(np.random.default_rng([7, 1]), 3000.0), "GT-7")
    _, cal, doc, model = bench.calibrated_probe(site, 1)
    return bench, site, well, cal, doc, model


@pytest.mark.parametrize("truth", ["model", "calibration"])
def test_the_ellipse_covers_its_runs(setup, truth):
    bench, site, well, cal, doc, model = setup
    sigma = (
        bench.model_sigmas(model, cal) if truth == "model" else bench.coefficient_sigmas(doc, "t")
    )
    sv = bench.plan_survey(well, 30.0, model, site)
    inside, mean_m2, m2 = bench.coverage(sv, cal, doc, sigma, site, 300, np.random.default_rng(11))
    assert len(m2) == 300
    # 300 runs: binomial sd 1.3 %, sd of the mean of chi2(3) 0.14; bounds at about 3 sd
    assert abs(inside - 0.95) < 0.04, inside
    assert abs(mean_m2 - 3.0) < 0.45, mean_m2


def test_a_too_small_ellipse_fails(setup):
    bench, site, well, cal, doc, model = setup
    sv = bench.plan_survey(well, 30.0, model, site)
    small = replace(sv, cov_td=sv.cov_td / 2.0)
    sigma = bench.coefficient_sigmas(doc, "t")
    inside, mean_m2, _ = bench.coverage(
        small, cal, doc, sigma, site, 300, np.random.default_rng(11)
    )
    assert mean_m2 > 4.5 and inside < 0.9


def test_the_table_compares_with_gyro_ns_and_reports_station_spacing(setup, capsys):
    bench, site, well, _, _, model = setup
    dense = bench.plan_survey(well, 30.0, model, site)
    sparse = bench.plan_survey(well, 100.0, model, site)
    assert 0.0 < dense.spacing_share < sparse.spacing_share < 1.0
    bench.main(["--runs", "40", "--spacing", "30", "--recalibrated", "5"])
    rows = [
        line.split() for line in capsys.readouterr().out.splitlines() if line.startswith("     30m")
    ]
    assert len(rows) == 4  # two truths, a new calibration per run, the sensor terms alone
    a_tool, a_gyro = float(rows[0][-3]), float(rows[0][-2])
    assert 0.0 < a_tool < a_gyro
