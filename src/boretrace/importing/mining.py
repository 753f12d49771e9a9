"""Mining desurvey tables: a survey table for many holes (hole id, depth, dip, azimuth)
and a collar table (hole id, easting, northing, elevation).

Dip is measured from the horizontal, so inclination = 90° − dip with dip counted
positive downward. Tables use either sign for "down": ``--dip-sign down`` says a positive
dip points down, ``up`` that a negative one does. Where neither the option nor the file
says, dips that all have one sign are taken as pointing down (a note says so); mixed
signs leave it open and are refused. Sentinels such as 90000 or −999 mean no data.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..units import LENGTH_M, length_unit
from .delimited import Table, find_table
from .survey import Imported, finish, resolve_north, resolve_unit

SENTINELS = (90000.0, -90000.0, 9999.0, -999.0, -9999.0, -99999.0, 99999.0, -99.0, 1e30, -1e30)


def _sentinel(values: NDArray) -> NDArray:
    bad = ~np.isfinite(values)
    for s in SENTINELS:
        bad |= np.isclose(values, s)
    return bad


def _hole_ids(table: Table) -> list[str]:
    k = table.header.columns["hole"]
    return [row[k].strip().strip('"') if k < len(row) else "" for row in table.rows]


def read_mining(
    path: str | Path,
    overrides: dict[str, str],
    depth_unit: str | None = None,
    north: str | None = None,
    dip_sign: str | None = None,
    hole: str | None = None,
    lengths: dict[str, float] | None = None,
) -> dict[str, Imported]:
    """Every hole of a mining survey table (or only ``hole``), as surveys in metres."""
    source = str(path)
    table = find_table(path, overrides, ("hole", "md", "dip", "azi"), mining=True)
    unit = resolve_unit(
        table.depth_unit,
        depth_unit,
        source,
        table.header_line,
        table.header.cells[table.header.columns["md"]].strip(),
        [],
    )
    holes = _hole_ids(table)
    md, dip, azi = (table.column(r) for r in ("md", "dip", "azi"))
    lines = np.array(table.lines)
    nodata = _sentinel(md) | _sentinel(dip)
    azi = np.where(_sentinel(azi), 0.0, azi)  # a vertical hole may have no azimuth
    signs = {float(np.sign(d)) for d in dip[~nodata] if d != 0}
    notes: list[str] = []
    if dip_sign is None:
        if len(signs) > 1:
            raise InputError(
                "dips have both signs, so the file leaves open which way is down "
                "(underground holes may point up): give --dip-sign down|up",
                source,
                table.header_line,
                table.header.cells[table.header.columns["dip"]].strip(),
            )
        dip_sign = "down" if signs == {1.0} else "up"
        notes.append(
            f"dips are all {'positive' if dip_sign == 'down' else 'negative'}: "
            "taken as pointing down (give --dip-sign if not)"
        )
    down = dip if dip_sign == "down" else -dip
    inc = 90.0 - down
    stated = table.north
    out: dict[str, Imported] = {}
    names = [h for k, h in enumerate(holes) if h and holes.index(h) == k]
    if hole is not None:
        if hole not in names:
            raise InputError(f"no hole {hole!r} (holes: {', '.join(names[:10])}…)", "--hole")
        names = [hole]
    lengths = lengths or {}
    for name in names:
        rows = np.flatnonzero(np.array([h == name for h in holes]) & ~nodata)
        h_md, h_inc, h_azi, h_lines = md[rows], inc[rows], azi[rows], lines[rows]
        end = lengths.get(name)
        if len(rows) == 1 and end is not None and end / LENGTH_M[unit] > h_md[0]:
            # one survey: a straight hole to the length the collar table gives
            h_md = np.append(h_md, end / LENGTH_M[unit])
            h_inc, h_azi, h_lines = (np.append(a, a[-1]) for a in (h_inc, h_azi, h_lines))
            notes.append(f"hole {name}: one survey, taken straight to its length {end:g} m")
        if len(h_md) < 2:
            notes.append(f"hole {name}: fewer than two stations with data, left out")
            continue
        cell = table.header.cells[table.header.columns["md"]].strip()
        survey = finish(source, h_md, unit, h_inc, h_azi, h_lines, {}, {"md_m": cell})
        out[name] = Imported(
            survey, resolve_north(stated, north, source), list(notes), {"hole": name}, {}, unit
        )
    if not out:
        raise InputError("no hole has two stations with data", source)
    return out


def read_collars(
    path: str | Path, depth_unit: str | None = None
) -> dict[str, tuple[float, float, float, float | None]]:
    """Collar easting, northing, elevation (and hole length, where given) per hole, in
    metres: the coordinates in the unit the header states, else the survey's."""
    table = find_table(path, {}, ("hole", "east", "north", "elev"), mining=True)
    header = table.header
    holes = _hole_ids(table)
    values = {}
    for role in ("east", "north", "elev", "length"):
        if role in header.columns:
            stated = length_unit(header.unit_of(role)) or depth_unit or table.depth_unit or "m"
            values[role] = table.column(role) * LENGTH_M[stated]
    out: dict[str, tuple[float, float, float, float | None]] = {}
    for k, hole in enumerate(holes):
        length = float(values["length"][k]) if "length" in values else None
        out[hole] = (
            float(values["east"][k]),
            float(values["north"][k]),
            float(values["elev"][k]),
            length,
        )
    return out
