"""Virtual turntable: the six-position 24-point table and the ±360° rotation table.

The probe sits in a cube on a single-axis turntable whose axis is tilted from the
vertical by a levelling error (up to the paper's 6′). In each position one body
axis points up along the turntable axis; ``heading_deg`` is the turntable angle,
growing clockwise seen from above, from an arbitrary zero that is not aligned with
north. Rotations turn the body about the up axis; "+" is counter-clockwise seen
from above (right-handed about the up axis).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..earth import Site
from ..sensors import SensorModel
from ..tables import POSITIONS
from .probe import NoiseSource, NoiseSpec, append_outputs, new_rows, noisy_outputs

HEADINGS = (0.0, 90.0, 180.0, 270.0)
_UP_NED = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True)
class Turntable:
    """Set-up errors of one calibration: levelling tilt and each position's north offset."""

    level_error_arcmin: float = 0.0
    level_error_azimuth_deg: float = 0.0
    north_offset_deg: tuple[float, ...] = field(default=(0.0,) * 6)

    @classmethod
    def random(cls, rng: np.random.Generator, max_level_arcmin: float = 6.0) -> Turntable:
        return cls(
            level_error_arcmin=float(rng.uniform(0.0, max_level_arcmin)),
            level_error_azimuth_deg=float(rng.uniform(0.0, 360.0)),
            north_offset_deg=tuple(float(x) for x in rng.uniform(0.0, 360.0, 6)),
        )

    def tilt(self) -> NDArray:
        """Rotation (NED) that carries the vertical onto the tilted turntable axis."""
        gamma = np.radians(self.level_error_arcmin / 60.0)
        beta = np.radians(self.level_error_azimuth_deg)
        axis = np.cross(_UP_NED, [np.cos(beta), np.sin(beta), 0.0])  # horizontal
        k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        return np.eye(3) + np.sin(gamma) * k + (1 - np.cos(gamma)) * (k @ k)

    def body_from_ned(self, position: str, heading_deg: float) -> NDArray:
        """NED → body rotation with ``position``'s axis up at turntable angle ``heading_deg``."""
        k = "XYZ".index(position[0])
        sign = 1.0 if position[1] == "+" else -1.0
        offset = self.north_offset_deg[POSITIONS.index(position)]
        az = np.radians(offset + heading_deg)
        cols = np.zeros((3, 3))
        cols[:, k] = sign * _UP_NED
        cols[:, (k + 1) % 3] = [np.cos(az), np.sin(az), 0.0]
        cols[:, (k + 2) % 3] = np.cross(cols[:, k], cols[:, (k + 1) % 3])
        return (self.tilt() @ cols).T

    def to_dict(self) -> dict[str, object]:
        return {
            "level_error_arcmin": self.level_error_arcmin,
            "level_error_azimuth_deg": self.level_error_azimuth_deg,
            "north_offset_deg": list(self.north_offset_deg),
            "heading_sense": "clockwise seen from above",
        }


def _static_vectors(site: Site, rot: NDArray) -> tuple[NDArray, NDArray]:
    return rot @ site.earth_rate_ned(), rot @ site.specific_force_ned()


def six_position_table(
    probe: SensorModel,
    noise: NoiseSpec,
    site: Site,
    table: Turntable,
    rng: np.random.Generator,
    duration_s: float = 120.0,
    headings: tuple[float, ...] = HEADINGS,
    temp_c: float = 25.0,
    handling_s: float = 60.0,
) -> dict[str, list]:
    """Rows of the six-position 24-point table, in the order the paper takes them."""
    source = NoiseSource(noise, rng)
    rows = new_rows("position", "heading_deg", "duration_s", "temp_c")
    t = 0.0
    for position in POSITIONS:
        for heading in headings:
            rate, force = _static_vectors(site, table.body_from_ned(position, heading))
            gyro, accel = noisy_outputs(probe, source, rate, force, t + duration_s / 2, duration_s)
            t += duration_s + handling_s
            rows["position"].append(position)
            rows["heading_deg"].append(float(heading))
            rows["duration_s"].append(float(duration_s))
            rows["temp_c"].append(float(temp_c))
            append_outputs(rows, gyro, accel)
    return rows


def rotation_table(
    probe: SensorModel,
    noise: NoiseSpec,
    site: Site,
    table: Turntable,
    rng: np.random.Generator,
    duration_s: tuple[float, float] = (60.0, 60.0),
) -> dict[str, list]:
    """Total gyro pulses over one +360° and one −360° turn with X, Y, Z up in turn.

    ``duration_s`` gives the (+, −) turn times; unequal times leave the bias and
    earth rate in the plain difference of eq. 49, which the fit removes.
    """
    source = NoiseSource(noise, rng)
    rows = {name: [] for name in ("axis_up", "direction", "duration_s", "g1", "g2", "g3")}
    t = 0.0
    turn = np.linspace(0.0, 360.0, 8, endpoint=False)
    for k, axis in enumerate("XYZ"):
        rots = [table.body_from_ned(f"{axis}+", h) for h in turn]
        rate = np.mean([r @ site.earth_rate_ned() for r in rots], axis=0)
        force = np.mean([r @ site.specific_force_ned() for r in rots], axis=0)
        for sign, dur in zip((1.0, -1.0), duration_s, strict=True):
            mean_rate, _ = noisy_outputs(probe, source, rate, force, t + dur / 2, dur)
            turned = sign * 360.0 * 3600.0 * probe.gyro_scale[:, k]
            total = mean_rate * dur + turned
            t += dur + 30.0
            rows["axis_up"].append(axis)
            rows["direction"].append("+" if sign > 0 else "-")
            rows["duration_s"].append(float(dur))
            append_outputs(rows, total)
    return rows
