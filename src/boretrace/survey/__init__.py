"""Survey solution of station tables, with per-station σ and quality checks."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..earth import Site
from ..sensors import SensorModel
from ..tables import ACCEL_COLUMNS, GYRO_COLUMNS, SPREAD_COLUMNS, Table
from .qc import DEFAULT_LIMITS, NEAR_VERTICAL_DEG, StationLimits, station_qc
from .solve import NoiseDensity, angle_sigma, solve_outputs

SURVEY_COLUMNS = (
    "station",
    "time",
    "inc_deg",
    "azi_deg",
    "gtf_deg",
    "g_total_ms2",
    "earth_rate_h_deg_h",
    "earth_rate_v_deg_h",
    "sigma_inc_deg",
    "sigma_azi_deg",
    "qc",
    "gyro_tf_deg",
    "sigma_gtf_deg",
    "sigma_gyro_tf_deg",
    "duration_s",
    "temp_c",
    "azi_ref",
)

__all__ = ["NEAR_VERTICAL_DEG", "SURVEY_COLUMNS", "NoiseDensity", "StationLimits", "solve_table"]


def _spread_ratio(table: Table, model: SensorModel, noise: NoiseDensity) -> NDArray | None:
    """Largest ratio of measured sample spread to the white-noise spread, per station."""
    if not (all(table.has(c) for c in SPREAD_COLUMNS) and table.has("sample_rate_hz")):
        return None
    spread = table.stack(SPREAD_COLUMNS)
    expected = noise.output_sigma(model, 1.0 / table["sample_rate_hz"])  # one sample's σ
    return np.max(spread / expected, axis=1)


def solve_table(
    table: Table,
    model: SensorModel,
    noise: NoiseDensity,
    site: Site,
    limits: StationLimits = DEFAULT_LIMITS,
) -> dict[str, NDArray]:
    """Solve every station of a station table; returns the survey columns."""
    gyro, accel = table.stack(GYRO_COLUMNS), table.stack(ACCEL_COLUMNS)
    duration = table["duration_s"]
    out = solve_outputs(model, gyro, accel)
    sigma_out = noise.output_sigma(model, duration)
    out.update(angle_sigma(model, gyro, accel, sigma_out))
    rate_sigma = np.max(noise.gyro_deg_h_rts) / np.sqrt(duration)
    qc, _ = station_qc(out, site, rate_sigma, _spread_ratio(table, model, noise), limits)
    n = len(table)
    return {
        "station": table["station"],
        "time": table["time"] if table.has("time") else np.full(n, "", dtype=object),
        **{k: out[k] for k in SURVEY_COLUMNS[2:8]},
        "sigma_inc_deg": out["sigma_inc_deg"],
        "sigma_azi_deg": out["sigma_azi_deg"],
        "qc": qc,
        "gyro_tf_deg": out["gyro_tf_deg"],
        "sigma_gtf_deg": out["sigma_gtf_deg"],
        "sigma_gyro_tf_deg": out["sigma_gyro_tf_deg"],
        "duration_s": duration,
        **({"temp_c": table["temp_c"]} if table.has("temp_c") else {}),
        "azi_ref": np.full(n, "true_north", dtype=object),
    }
