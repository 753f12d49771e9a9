"""A job built from known truth, for the job tests: a deviated well surveyed on the way in
and out by the virtual probe, the tool's raw records (64-byte layout of docs/protocol.md,
encoded here independently of the firmware), a winch depth log in true time, and a tool
clock with a known offset and drift."""

from __future__ import annotations

import binascii
import struct
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np
import pytest

from boretrace.attitude import body_from_angles
from boretrace.calfile import FORMAT as CAL_FORMAT
from boretrace.calfile import model_to_dict
from boretrace.device.messages import Record
from boretrace.earth import Site
from boretrace.fileio import write_json
from boretrace.job import add_depth, init_job, update_job
from boretrace.job.folder import ClockCheck
from boretrace.job.records import download_document
from boretrace.sensors import SensorModel
from boretrace.sim.probe import NoiseSource, NoiseSpec, noisy_outputs, random_probe
from boretrace.tables import format_time, write_table

LATITUDE, LONGITUDE, HEIGHT = 34.0, 108.9, 420.0
SERIAL, EPOCH = 42, 3
T0 = datetime(2026, 3, 1, 8, 0, 0, tzinfo=UTC)  # true time of the first measurement's due
SET_UP = T0 - timedelta(seconds=900)  # the tool's clock set and checked against the PC
INTERVAL_S, WARMUP_S, AVERAGING_S = 180, 60, 60
STILL_MARGIN_S = 12.0  # the winch stops this long before and after each averaging window


def encode_record(
    seq: int,
    time: int,
    angles: tuple[float, float, float] | None,
    raw: tuple[float, ...] | None,
    module_temp_c: float | None,
    borehole_temp_c: float | None,
    status_extra: int = 0,
    duration_s: int = AVERAGING_S,
    epoch: int = EPOCH,
) -> bytes:
    """One 64-byte record with its CRC-32 (docs/protocol.md, "Record")."""
    status = 0x08 | status_extra
    inc = azi = tf = 0
    if angles is not None:
        status |= 0x01
        inc, azi, tf = (round(a * 1e4) for a in angles)
    if raw is not None:
        status |= 0x02
    if borehole_temp_c is not None:
        status |= 0x04

    def temp(t: float | None) -> int:
        return -32768 if t is None else round(t * 100)

    body = struct.pack(
        "<IIIiiihh6fHHHH",
        epoch,
        seq,
        time,
        inc,
        azi,
        tf,
        temp(module_temp_c),
        temp(borehole_temp_c),
        *(raw if raw is not None else (0.0,) * 6),
        status,
        0 if raw is not None else 0x0001,
        duration_s,
        1 if raw is not None else 3,
    )
    return body + struct.pack("<I", binascii.crc32(body))


def truth_angles(md: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The well: nearly vertical to 100 m, build 3°/30 m to 30° at 400 m while turning from
    60° to 75° azimuth, then a tangent."""
    md = np.asarray(md, dtype=float)
    inc = 0.3 + np.clip(md - 100.0, 0.0, 300.0) * 0.1 * (29.7 / 30.0)
    azi = 60.0 + np.clip(md - 100.0, 0.0, 300.0) / 20.0
    return inc, azi


@dataclass
class Slot:
    """One scheduled measurement: where the probe is (None: moving) and what it records."""

    depth_m: float | None
    leg: str
    failed: bool = False
    surface: bool = False


@dataclass
class JobCase:
    """The job folder and its truth, one array entry per record."""

    job_dir: Path
    cal: Path
    depth_log: Path
    probe: SensorModel
    offset_s: float
    drift_ppm: float
    md: np.ndarray  # true depth of the records taken at a station (NaN: moving, failed…)
    inc: np.ndarray  # true attitude during each record
    azi: np.ndarray
    leg: list[str]
    moving: np.ndarray
    failed: np.ndarray
    surface: np.ndarray
    true_end_s: np.ndarray  # true time at the end of each averaging window

    def tool_s(self, true_s: float | np.ndarray) -> np.ndarray:
        """The tool's clock reading at a true time: offset at set-up plus linear drift."""
        true_s = np.asarray(true_s, dtype=float)
        return true_s + self.offset_s + self.drift_ppm * 1e-6 * (true_s - SET_UP.timestamp())

    def true_s(self, tool_s: float | np.ndarray) -> np.ndarray:
        """The true time at a tool-clock reading (the inverse of :meth:`tool_s`)."""
        tool_s = np.asarray(tool_s, dtype=float)
        return SET_UP.timestamp() + (tool_s - self.offset_s - SET_UP.timestamp()) / (
            1 + self.drift_ppm * 1e-6
        )


def slots(post_check: bool = False) -> list[Slot]:
    """A surface check, 16 in-run stations every 50 m with two records taken while moving,
    a failed measurement, and 7 out-run stations every 100 m (and, with ``post_check``,
    a surface check after the run)."""
    out = [Slot(0.0, "", surface=True)]
    for depth in np.arange(50.0, 801.0, 50.0):
        out.append(Slot(float(depth), "in"))
        if depth in (300.0, 550.0):
            out.append(Slot(None, "in"))  # the winch keeps going through this measurement
    out.append(Slot(None, "out", failed=True))
    out += [Slot(float(d), "out") for d in np.arange(700.0, 99.0, -100.0)]
    return out + ([Slot(0.0, "", surface=True)] if post_check else [])


def write_cal(path: Path, probe: SensorModel, noise: NoiseSpec, bias_shift: float = 0.0) -> Path:
    """A cal.json holding the probe's true coefficients (optionally a gyro bias shifted)."""
    coeffs = model_to_dict(probe)
    coeffs["gyro"]["bias_deg_h"] = [b + bias_shift for b in coeffs["gyro"]["bias_deg_h"]]
    # the 1σ a six-position calibration states (the error model is made from them)
    k_a = np.linalg.norm(probe.accel_scale, axis=1)[:, None]
    k_g = probe.gyro_equivalent[:, None]
    coeffs["accelerometer"]["bias_sigma"] = (5e-6 * 9.80665 * k_a[:, 0]).tolist()
    coeffs["accelerometer"]["scale_sigma"] = (np.full((3, 3), 1e-5) * k_a).tolist()
    coeffs["gyro"]["scale_sigma"] = (np.full((3, 3), 1e-5) * k_g).tolist()
    coeffs["gyro"]["bias_deg_h_sigma"] = [0.003] * 3
    coeffs["gyro"]["g_sensitivity_deg_h_per_g_sigma"] = np.full((3, 3), 0.002).tolist()
    write_json(
        path,
        {
            "format": CAL_FORMAT,
            "version": 1,
            **coeffs,
            "noise": {
                "gyro_density_deg_h_rts": [noise.gyro_density_deg_h_rts] * 3,
                "accel_density_ms2_rts": [noise.accel_density_ms2_rts] * 3,
            },
        },
    )
    return path


def build_job(
    root: Path,
    seed: int = 5,
    offset_s: float = 30.0,
    drift_ppm: float = 150.0,
    clock_checks: int = 2,
    check_attitude: tuple[float, float] = (0.8, 200.0),
    post_check: bool = False,
) -> JobCase:
    """Make the job folder ``root/job`` with raw records, depth log and clock checks; the
    surface checks stand at ``check_attitude`` (inclination, azimuth: by default the rig
    floor's mouse hole, slightly tilted)."""
    rng = np.random.default_rng(seed)
    probe, noise = random_probe(rng), NoiseSpec.quiet()
    site = Site(LATITUDE, HEIGHT)
    plan = slots(post_check)
    n = len(plan)
    case = JobCase(
        job_dir=root / "job",
        cal=write_cal(root / "cal.json", probe, noise),
        depth_log=root / "depth_log.csv",
        probe=probe,
        offset_s=offset_s,
        drift_ppm=drift_ppm,
        md=np.full(n, np.nan),
        inc=np.full(n, np.nan),
        azi=np.full(n, np.nan),
        leg=[s.leg for s in plan],
        moving=np.array([s.depth_m is None and not s.failed for s in plan]),
        failed=np.array([s.failed for s in plan]),
        surface=np.array([s.surface for s in plan]),
        true_end_s=np.zeros(n),
    )
    # The schedule runs on the tool's clock: measurement k is due at first + k·interval
    # tool seconds. The winch stops at each station's depth around its true window.
    first_due_tool = float(case.tool_s(T0.timestamp()))
    knots_t, knots_d = [T0.timestamp() - 600.0], [0.0]
    tool_end = []
    for k, slot in enumerate(plan):
        if slot.surface:
            # MEASURE_NOW on the surface before lowering, or well after the probe is out
            due_true = T0.timestamp() - 400.0 if k == 0 else knots_t[-1] + 1200.0
        else:
            due_true = float(case.true_s(first_due_tool + (k - 1) * INTERVAL_S))
        end_true = due_true + AVERAGING_S
        case.true_end_s[k] = end_true
        tool_end.append(round(float(case.tool_s(end_true))))
        if slot.depth_m is not None and not slot.surface:
            knots_t += [due_true - STILL_MARGIN_S, end_true + STILL_MARGIN_S]
            knots_d += [slot.depth_m, slot.depth_m]
            case.md[k] = slot.depth_m
    knots_t += [knots_t[-1] + 400.0]
    knots_d += [0.0]
    knots_t, knots_d = np.array(knots_t), np.array(knots_d)

    data = bytearray()
    source = NoiseSource(noise, rng)
    for k, slot in enumerate(plan):
        end_true = case.true_end_s[k]
        mid = end_true - AVERAGING_S / 2
        depth = float(np.interp(mid, knots_t, knots_d))
        inc, azi = truth_angles(np.array([max(depth, 0.0)]))
        inc, azi = float(inc[0]), float(azi[0])
        if slot.surface:
            inc, azi = check_attitude
        tf = float(rng.uniform(0.0, 360.0))
        case.inc[k], case.azi[k] = inc, azi
        rot = body_from_angles(inc, azi, tf)
        rate, force = rot @ site.earth_rate_ned(), rot @ site.specific_force_ned()
        gyro, accel = noisy_outputs(probe, source, rate, force, mid, AVERAGING_S)
        raw = None if slot.failed else (*gyro, *accel)
        module = None
        if not slot.failed:
            module = (
                inc + rng.normal(0, 0.01),
                (azi + rng.normal(0, 0.05)) % 360.0,
                (tf + rng.normal(0, 0.05)) % 360.0,
            )
        data += encode_record(
            seq=k,
            time=tool_end[k],
            angles=module,
            raw=raw,
            module_temp_c=None if slot.failed else 25.0 + 0.02 * depth,
            borehole_temp_c=15.0 + 0.03 * depth,
            status_extra=0x10 if slot.surface else 0,
        )

    # Winch log at 1 Hz in true time, depth to the centimetre, speed from the path.
    t = np.arange(np.ceil(knots_t[0]), np.floor(knots_t[-1]) + 1.0)
    depth = np.round(np.interp(t, knots_t, knots_d), 2)
    seg = np.clip(np.searchsorted(knots_t, t, "right") - 1, 0, len(knots_t) - 2)
    speed = np.diff(knots_d)[seg] / np.diff(knots_t)[seg]
    write_table(
        case.depth_log,
        {
            "time": [format_time(datetime.fromtimestamp(s, UTC)) for s in t],
            "depth_m": depth,
            "tension_kn": np.full(len(t), 4.2),
            "speed_m_s": np.round(speed, 3),
        },
        {"depth_m": ".2f", "tension_kn": ".1f", "speed_m_s": ".3f"},
    )

    init_job(case.job_dir, case.cal, "GT-7", LATITUDE, LONGITUDE, HEIGHT, tool_serial=SERIAL)
    raw_dir = case.job_dir / "raw"
    raw_dir.mkdir()
    (raw_dir / "records.bin").write_bytes(bytes(data))
    write_json(
        raw_dir / "download.json",
        download_document(bytes(data), SERIAL, EPOCH, format_time(T0 + timedelta(hours=3))),
    )
    after = datetime.fromtimestamp(knots_t[-1] + 300.0, UTC)
    checks = [
        ClockCheck(when, datetime.fromtimestamp(float(case.tool_s(when.timestamp())), UTC))
        for when in (SET_UP, after)[:clock_checks]
    ]
    update_job(case.job_dir, clock_checks=checks)
    add_depth(case.job_dir, case.depth_log)
    return case


def test_encoded_records_decode_as_the_tool_wrote_them(tmp_path):
    raw = (21.5, -3.25, 14.0, 120.5, -60.0, 9999.0)
    data = encode_record(7, 1_772_000_000, (12.3456, 359.9999, 180.0), raw, 88.5, None)
    rec = Record.parse(data)
    assert (rec.epoch, rec.seq, rec.time) == (EPOCH, 7, 1_772_000_000)
    assert (rec.inc_deg, rec.azi_deg, rec.tf_deg) == (12.3456, 359.9999, 180.0)
    assert rec.raw == raw
    assert rec.module_temp_c == 88.5 and rec.borehole_temp_c is None
    assert rec.has_angles and rec.status & 0x02 and not rec.status & 0x04
    broken = bytearray(data)
    broken[20] ^= 0x01
    with pytest.raises(ValueError, match="CRC"):
        Record.parse(bytes(broken))
