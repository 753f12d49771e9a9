"""The trajectory listing: its columns (TVD, TVDSS, offsets, rates, VS, closure), units, files.

Rows are in MD order. Rates belong to the interval from the previous row to this one
(zero on the first row): dogleg severity from the angle between the two directions,
build from the change of inclination, turn from the change of azimuth the short way
round (no value, an empty cell, where either row is vertical: a vertical row's azimuth
is arbitrary, so a turn from it would be a number made up), each per 30 m
(``--units m``), per 100 ft (``--units ft``) or per 100 US survey feet
(``--units usft``). Vertical section and closure are measured from the north/east
origin (the slot), TVDSS = TVD − datum elevation (the elevation of the depth reference
above sea level, so TVDSS is positive below sea level). The listing CSV and its
``.meta.json`` sidecar are written so that neither appears unless both could be written.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..fileio import atomic_open
from ..tables import write_table
from ..units import LENGTH_M, rate_course
from .methods import wrap_180
from .mincurve import dogleg, unit_tangent

AZI_REF = {"true": "true_north", "grid": "grid_north"}
"""North reference → the ``azi_ref`` value written on every row."""

EXTRA_UNITS = {"gtf_deg": "deg", "time": "ISO 8601 UTC", "temp_c": "degC"}

VERTICAL_INC_DEG = 1e-6
"""A row this close to vertical (inclination 0 or 180 deg) has no azimuth to turn from."""


@dataclass(frozen=True)
class Rows:
    """Listing rows before units: MD (m), angles (deg, in the listing's north reference),
    positions (north, east, TVD in m, listing axes) and any carried-through columns."""

    md_m: NDArray
    inc_deg: NDArray
    azi_deg: NDArray
    pos_ned_m: NDArray
    extras: Mapping[str, NDArray] = field(default_factory=dict)


def rates(
    md_m: ArrayLike, inc_deg: ArrayLike, azi_deg: ArrayLike, course_m: float
) -> tuple[NDArray, NDArray, NDArray]:
    """Dogleg severity, build and turn rates per ``course_m`` of MD (deg), first row 0;
    turn NaN (no value) on an interval that starts or ends at a vertical row."""
    md, inc, azi = (np.asarray(a, dtype=float) for a in (md_m, inc_deg, azi_deg))
    t = unit_tangent(inc, azi)
    per = course_m / np.diff(md)
    zero = np.zeros(1)
    dls = np.concatenate([zero, np.degrees(dogleg(t[:-1], t[1:])) * per])
    build = np.concatenate([zero, np.diff(inc) * per])
    vertical = (inc < VERTICAL_INC_DEG) | (inc > 180.0 - VERTICAL_INC_DEG)
    turn = np.where(vertical[:-1] | vertical[1:], np.nan, wrap_180(np.diff(azi)) * per)
    return dls, build, np.concatenate([zero, turn])


def closure(north_m: ArrayLike, east_m: ArrayLike) -> tuple[NDArray, NDArray]:
    """Horizontal distance from the origin and its azimuth (deg, [0, 360); 0 at the origin)."""
    n, e = np.asarray(north_m, dtype=float), np.asarray(east_m, dtype=float)
    return np.hypot(n, e), np.mod(np.degrees(np.arctan2(e, n)), 360.0)


def vertical_section(north_m: ArrayLike, east_m: ArrayLike, azimuth_deg: float) -> NDArray:
    """Horizontal offset projected on the vertical-section azimuth, m."""
    a = np.radians(azimuth_deg)
    return np.asarray(north_m) * np.cos(a) + np.asarray(east_m) * np.sin(a)


def columns(
    rows: Rows, north: str, units: str, vs_azimuth_deg: float, datum_elevation_m: float
) -> dict[str, Any]:
    """The listing's columns in order (see docs/trajectory.md), in ``units`` (m, ft, usft)."""
    length, lu = LENGTH_M[units], units
    course, ru = rate_course(units)
    north_m, east_m, tvd_m = rows.pos_ned_m.T
    dls, build, turn = rates(rows.md_m, rows.inc_deg, rows.azi_deg, course)
    dist, dist_azi = closure(north_m, east_m)
    out: dict[str, Any] = {
        f"md_{lu}": rows.md_m / length,
        "inc_deg": rows.inc_deg,
        "azi_deg": rows.azi_deg,
        f"tvd_{lu}": tvd_m / length,
        f"tvdss_{lu}": (tvd_m - datum_elevation_m) / length,
        f"north_{lu}": north_m / length,
        f"east_{lu}": east_m / length,
        f"dls_deg_{ru}": dls,
        f"build_deg_{ru}": build,
        f"turn_deg_{ru}": turn,
        f"vs_{lu}": vertical_section(north_m, east_m, vs_azimuth_deg) / length,
        f"closure_{lu}": dist / length,
        "closure_azi_deg": dist_azi,
    }
    out.update(rows.extras)
    out["azi_ref"] = [AZI_REF[north]] * len(rows.md_m)
    return out


def column_units(names: list[str]) -> dict[str, str | None]:
    """Unit of each listing column, read from its name (``azi_ref`` has none)."""
    units: dict[str, str | None] = {}
    for name in names:
        if name in EXTRA_UNITS:
            units[name] = EXTRA_UNITS[name]
        elif name == "azi_ref":
            units[name] = None
        elif "_deg_" in name:
            units[name] = "deg/" + name.rsplit("_", 1)[1]
        else:
            units[name] = name.rsplit("_", 1)[1]
    return units


def meta_path(listing_path: str | Path) -> Path:
    """Where the sidecar of a listing goes: ``listing.csv`` → ``listing.csv.meta.json``."""
    path = Path(listing_path)
    return path.with_name(path.name + ".meta.json")


def blank_missing(values: Any) -> Any:
    """Cells of one column: NaN (no value) as an empty cell, everything else as it is (a
    column without NaN is returned unchanged)."""
    column = np.asarray(values)
    if column.dtype.kind != "f" or not np.isnan(column).any():
        return values
    return ["" if np.isnan(v) else v for v in column.tolist()]


def write_listing(path: str | Path, table: Mapping[str, Any], meta: Mapping[str, Any]) -> Path:
    """Write the listing CSV (no value: an empty cell) and its sidecar; neither is left
    behind if either fails."""
    sidecar = meta_path(path)
    with atomic_open(sidecar) as handle:
        json.dump(dict(meta), handle, indent=2)
        handle.write("\n")
        write_table(path, {name: blank_missing(col) for name, col in table.items()})
    return sidecar
