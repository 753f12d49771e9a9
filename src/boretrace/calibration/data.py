"""Calibration inputs: the six-position and rotation tables, checked and aggregated.

Rows of one position and heading are averaged, weighted by duration (a white-noise
mean of ``T`` seconds has variance ∝ 1/T). Each position must have four headings
90° apart, since the scheme relies on the horizontal earth rate and gravity summing
to zero over them (paper eqs. 32–39).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..tables import ACCEL_COLUMNS, GYRO_COLUMNS, POSITIONS, Table

HEADING_TOLERANCE_DEG = 2.0


@dataclass(frozen=True)
class SixPositionData:
    """Point means, shape (6 positions in POSITIONS order, 4 headings[, 3 axes])."""

    source: str
    heading_deg: NDArray
    duration_s: NDArray
    temp_c: NDArray
    gyro: NDArray  # pulses/s
    accel: NDArray  # pulses/s
    line: NDArray  # first line of each point's rows

    @property
    def up_axis(self) -> NDArray:
        """Index 0, 1, 2 of the body axis pointing up in each position."""
        return np.array([POSITIONS.index(p) % 3 for p in POSITIONS])

    @property
    def up_sign(self) -> NDArray:
        """+1 for X+, Y+, Z+; −1 for X−, Y−, Z−."""
        return np.array([1.0 if p[1] == "+" else -1.0 for p in POSITIONS])


@dataclass(frozen=True)
class RotationData:
    """Rows of the rotation table: total gyro pulses over each whole turn."""

    source: str
    axis: NDArray  # 0, 1, 2 for X, Y, Z up
    sign: NDArray  # +1 or −1
    duration_s: NDArray
    pulses: NDArray  # (rows, 3)
    line: NDArray


def _heading_key(h: float) -> float:
    return round(h % 360.0, 6) % 360.0


def six_position_data(table: Table) -> SixPositionData:
    """Aggregate a six-position table; raise InputError for a missing/extra position or heading."""
    src = table.path
    pos = table["position"]
    heads = table["heading_deg"]
    dur = table["duration_s"]
    temp = table["temp_c"] if table.has("temp_c") else np.full(len(table), np.nan)
    gyro = table.stack(GYRO_COLUMNS)
    accel = table.stack(ACCEL_COLUMNS)
    shape = (6, 4)
    out = {k: np.zeros(shape) for k in ("heading", "duration", "temp", "line")}
    out_g, out_a = np.zeros((*shape, 3)), np.zeros((*shape, 3))
    for p, name in enumerate(POSITIONS):
        rows = np.flatnonzero(pos == name)
        if rows.size == 0:
            raise InputError(
                f"position {name} is missing: the table needs all six of {', '.join(POSITIONS)}",
                src,
                field="position",
            )
        keys = np.array([_heading_key(h) for h in heads[rows]])
        distinct = sorted(set(keys.tolist()))
        first = int(table.lines[rows[0]])
        listed = ", ".join(f"{h:g}" for h in distinct)
        if len(distinct) < 4:
            raise InputError(
                f"position {name} has {len(distinct)} heading(s) ({listed}); the 24-point "
                "scheme needs four, 90 deg apart",
                src,
                first,
                "heading_deg",
            )
        if len(distinct) > 4:
            raise InputError(
                f"position {name} has {len(distinct)} headings ({listed}); expected four: "
                "is the position duplicated or mislabelled?",
                src,
                first,
                "heading_deg",
            )
        steps = np.diff([*distinct, distinct[0] + 360.0])
        if np.max(np.abs(steps - 90.0)) > HEADING_TOLERANCE_DEG:
            raise InputError(
                f"position {name} headings ({listed}) are not 90 deg apart",
                src,
                first,
                "heading_deg",
            )
        for k, key in enumerate(distinct):
            sel = rows[keys == key]
            w = dur[sel]
            out["heading"][p, k] = heads[sel[0]]
            out["duration"][p, k] = w.sum()
            out["temp"][p, k] = np.average(temp[sel], weights=w)
            out["line"][p, k] = table.lines[sel[0]]
            out_g[p, k] = np.average(gyro[sel], axis=0, weights=w)
            out_a[p, k] = np.average(accel[sel], axis=0, weights=w)
    return SixPositionData(
        src,
        out["heading"],
        out["duration"],
        out["temp"],
        out_g,
        out_a,
        out["line"].astype(int),
    )


def rotation_data(table: Table) -> RotationData:
    """Check that every axis has a + and a − turn and collect the rows."""
    axis = np.array(["XYZ".index(a) for a in table["axis_up"]])
    sign = np.where(table["direction"] == "+", 1.0, -1.0)
    for k, name in enumerate("XYZ"):
        for s, word in ((1.0, "+"), (-1.0, "-")):
            if not np.any((axis == k) & (sign == s)):
                raise InputError(
                    f"no {word}360 deg turn with {name} up: each of X, Y, Z needs a + and a - turn",
                    table.path,
                    field="axis_up" if not np.any(axis == k) else "direction",
                )
    return RotationData(
        table.path,
        axis,
        sign,
        table["duration_s"],
        table.stack(GYRO_COLUMNS),
        table.lines,
    )
