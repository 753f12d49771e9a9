"""The temperature log of a processing run against the job's constructed truth (borehole
15 °C + 0.03 °C/m of MD, module 25 °C + 0.02 °C/m): the time-indexed LAS raw log read
back with lasio, the gradient table and the report's figure."""

from __future__ import annotations

import csv

import lasio
import numpy as np
import pytest
from test_job_data import build_job

from boretrace.errors import InputError
from boretrace.export.las import epoch_seconds
from boretrace.job import process_job, read_records
from boretrace.job.folder import RECORDS_FILE
from boretrace.job.records import RAW_COLUMNS


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    return build_job(tmp_path_factory.mktemp("templog"))


@pytest.fixture(scope="module")
def result(case):
    return process_job(case.job_dir)


def test_raw_log_reads_back_with_lasio(case, result):
    las = lasio.read(str(result.outputs["raw_log"]))
    assert las.curves[0].mnemonic == "TIME" and las.curves[0].unit == "s"
    assert "1970" in las.curves[0].descr
    st = result.stations
    timed = st["time"] != ""
    assert las.index == pytest.approx(epoch_seconds(st["time"][timed]), abs=1e-3)
    assert np.all(np.diff(las.index) > 0)
    assert np.array_equal(np.isnan(las["BTMP"]), np.isnan(st["borehole_temp_c"][timed]))
    assert las["BTMP"] == pytest.approx(st["borehole_temp_c"][timed], nan_ok=True)
    assert las["MTMP"] == pytest.approx(st["module_temp_c"][timed], nan_ok=True)
    assert las.curves["BTMP"].unit == "degC" and las.curves["G1"].unit == "pulses/s"
    records = [
        r for r, ok in zip(read_records(case.job_dir / RECORDS_FILE), timed, strict=True) if ok
    ]
    raw = np.array([r.raw if r.status & 0x02 else [np.nan] * 6 for r in records])
    for k, name in enumerate(RAW_COLUMNS):
        assert las[name.upper()] == pytest.approx(raw[:, k], rel=1e-6, nan_ok=True)
    # the true temperatures at the stations' true depths
    at = np.isfinite(case.md) & timed
    assert las["BTMP"][at[timed]] == pytest.approx(15.0 + 0.03 * case.md[at], abs=0.006)


def test_gradient_table_matches_the_truth(case, result):
    with open(result.outputs["gradients"]) as handle:
        rows = list(csv.DictReader(handle))
    assert rows and all(float(r["sigma_c_per_km"]) >= 0 for r in rows)
    listing = result.listing
    top, bottom = float(rows[0]["top_tvd_m"]), float(rows[-1]["bottom_tvd_m"])
    md_of = lambda tvd: np.interp(tvd, listing["tvd_m"], listing["md_m"])  # noqa: E731
    assert float(rows[0]["top_temp_c"]) == pytest.approx(15 + 0.03 * md_of(top), abs=0.1)
    assert float(rows[-1]["bottom_temp_c"]) == pytest.approx(15 + 0.03 * md_of(bottom), abs=0.1)
    # a deviated hole: TVD grows more slowly than MD, so the gradient in TVD is at least 30
    assert all(float(r["gradient_c_per_km"]) > 29.5 for r in rows)
    page = (result.run_dir / "report" / "index.html").read_text()
    assert "geothermal gradient" in page
    assert (result.run_dir / "report" / "gradient.png").read_bytes()[:4] == b"\x89PNG"


def test_given_intervals_and_bad_ones(case, result):
    tvd = np.asarray(result.listing["tvd_m"])
    mid = float(np.round(0.5 * (tvd[0] + tvd[-1])))
    again = process_job(case.job_dir, temperature_intervals_m=[mid])
    with open(again.outputs["gradients"]) as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 2 and float(rows[0]["bottom_tvd_m"]) == mid
    runs = sorted(p.name for p in (case.job_dir / "runs").iterdir())
    with pytest.raises(InputError, match="between the TVDs"):
        process_job(case.job_dir, temperature_intervals_m=[1e5])
    assert sorted(p.name for p in (case.job_dir / "runs").iterdir()) == runs
