"""Shared test fixtures: a virtual probe calibrated on a virtual turntable."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from boretrace.calibration import Calibration, calibrate
from boretrace.calibration.data import rotation_data, six_position_data
from boretrace.earth import Site
from boretrace.sensors import SensorModel
from boretrace.sim.probe import NoiseSpec, random_probe
from boretrace.sim.turntable import Turntable, rotation_table, six_position_table
from boretrace.tables import ROTATION, SIX_POSITION, read_table, write_table


@dataclass
class CalCase:
    probe: SensorModel
    noise: NoiseSpec
    site: Site
    table: Turntable
    six_path: Path
    rot_path: Path
    cal: Calibration


def run_calibration(
    tmp_path: Path,
    seed: int = 1,
    latitude: float = 34.0,
    noise: NoiseSpec | None = None,
    level_arcmin: float | None = None,
    turn_durations: tuple[float, float] = (60.0, 60.0),
    earth_rate: float | None = None,
    heading_sign: float = 1.0,
) -> CalCase:
    """Simulate both tables to CSV, read them back and calibrate (the CLI's path)."""
    rng = np.random.default_rng(seed)
    probe = random_probe(rng)
    noise = NoiseSpec.quiet() if noise is None else noise
    site = (
        Site(latitude, 200.0)
        if earth_rate is None
        else Site(latitude, 200.0, earth_rate_deg_h=earth_rate)
    )
    table = Turntable.random(rng)
    if level_arcmin is not None:
        table = Turntable(level_arcmin, table.level_error_azimuth_deg, table.north_offset_deg)
    six = six_position_table(probe, noise, site, table, rng)
    six["heading_deg"] = [heading_sign * h for h in six["heading_deg"]]
    rot = rotation_table(probe, noise, site, table, rng, turn_durations)
    six_path, rot_path = tmp_path / f"six_{seed}.csv", tmp_path / f"rot_{seed}.csv"
    write_table(six_path, six)
    write_table(rot_path, rot)
    data = six_position_data(read_table(six_path, SIX_POSITION))
    rdata = rotation_data(read_table(rot_path, ROTATION))
    return CalCase(probe, noise, site, table, six_path, rot_path, calibrate(data, rdata, site))


@pytest.fixture
def cal_case(tmp_path: Path) -> CalCase:
    return run_calibration(tmp_path)
