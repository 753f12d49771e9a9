"""File-level simulations behind ``boretrace simulate``: tables plus their truth."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

import numpy as np

from ..attitude import angles_from_body, body_from_angles
from ..calfile import model_from_dict, model_to_dict, read_json
from ..earth import Site
from ..errors import InputError
from ..fileio import write_json
from ..inputs import json_number
from ..sensors import SensorModel
from ..tables import Column, read_table, write_table
from .probe import NoiseSpec, random_probe
from .stations import random_attitudes, station_table
from .turntable import Turntable, rotation_table, six_position_table

TRUTH_FORMAT = "boretrace-sim-truth"
ATTITUDES = (
    Column("inc_deg", lo=0.0, hi=180.0, unit="deg"),
    Column("azi_deg", lo=-360.0, hi=720.0, unit="deg"),
    Column("gtf_deg", lo=-360.0, hi=720.0, unit="deg"),
)
MAX_STATIONS = 100_000
"""Most stations `simulate stations` makes (about 40 s; a million takes minutes)."""


def make_probe(seed: int, quiet: bool) -> tuple[SensorModel, NoiseSpec, np.random.Generator]:
    """A random probe and noise spec from ``seed``; the generator continues the stream."""
    rng = np.random.default_rng(seed)
    return random_probe(rng), NoiseSpec.quiet() if quiet else NoiseSpec(), rng


def write_calibration(
    out_dir: Path,
    site: Site,
    seed: int,
    duration_s: float,
    turn_durations_s: tuple[float, float],
    level_error_arcmin: float | None,
    quiet: bool,
) -> None:
    """six_position.csv, rotation.csv and truth.json for a random probe."""
    probe, noise, rng = make_probe(seed, quiet)
    table = Turntable.random(rng)
    if level_error_arcmin is not None:
        table = Turntable(level_error_arcmin, table.level_error_azimuth_deg, table.north_offset_deg)
    six = six_position_table(probe, noise, site, table, rng, duration_s)
    rot = rotation_table(probe, noise, site, table, rng, turn_durations_s)
    write_table(out_dir / "six_position.csv", six)
    write_table(out_dir / "rotation.csv", rot)
    truth = {
        "format": TRUTH_FORMAT,
        "version": 1,
        "seed": seed,
        **model_to_dict(probe),
        "noise": noise.to_dict(),
        "site": site.to_dict(),
        "turntable": table.to_dict(),
        "six_position_duration_s": duration_s,
        "turn_durations_s": list(turn_durations_s),
    }
    write_json(out_dir / "truth.json", truth)


def read_truth(path: Path) -> tuple[SensorModel, NoiseSpec]:
    """The probe and noise of a truth.json."""
    data = read_json(path)
    if data.get("format") != TRUTH_FORMAT:
        raise InputError(
            f"not a virtual-probe truth file (format must be {TRUTH_FORMAT!r})",
            path,
            field="format",
        )
    names = {f.name for f in fields(NoiseSpec)}
    noise_data = data.get("noise", {})
    if not isinstance(noise_data, dict):
        raise InputError("expected an object", path, field="noise")
    noise = NoiseSpec(
        **{
            k: json_number(noise_data, k, path, f"noise.{k}", 0.0, 1e6)
            for k in noise_data
            if k in names
        }
    )
    return model_from_dict(data, str(path)), noise


def write_stations(
    out_dir: Path,
    site: Site,
    seed: int,
    count: int,
    attitudes: Path | None,
    inc_range: tuple[float, float],
    duration_s: float,
    probe_file: Path | None,
    quiet: bool,
    sample_rate_hz: float | None = None,
) -> None:
    """stations.csv and truth.csv for the probe of ``probe_file`` (or a new one)."""
    probe, noise, rng = make_probe(seed, quiet)
    if probe_file is not None:
        probe, noise = read_truth(probe_file)
        if quiet:
            noise = NoiseSpec(**{**noise.to_dict(), "gyro_bi_deg_h": 0.0, "accel_bi_ug": 0.0})
    if attitudes is not None:
        t = read_table(attitudes, ATTITUDES)
        if len(t) > MAX_STATIONS:
            raise InputError(
                f"{len(t)} attitudes; at most {MAX_STATIONS} stations are simulated",
                attitudes,
                int(t.lines[MAX_STATIONS]),
            )
        inc, azi, tf = t["inc_deg"], t["azi_deg"], t["gtf_deg"]
    else:
        inc, azi, tf = random_attitudes(rng, count, inc_range)
    rows = station_table(
        probe, noise, site, inc, azi, tf, rng, duration_s, sample_rate_hz=sample_rate_hz
    )
    angles = angles_from_body(body_from_angles(inc, azi, tf))
    truth = {
        "station": rows["station"],
        "inc_deg": np.asarray(inc, dtype=float),
        "azi_deg": np.asarray(azi, dtype=float) % 360.0,
        "gtf_deg": np.asarray(tf, dtype=float) % 360.0,
        "gyro_tf_deg": angles["gyro_tf_deg"],
    }
    write_table(out_dir / "stations.csv", rows)
    write_table(out_dir / "truth.csv", truth)
