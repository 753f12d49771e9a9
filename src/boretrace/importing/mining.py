"""Mining desurvey tables: a survey table for many holes (hole id, depth, dip, azimuth)
and a collar table (hole id, easting, northing, elevation).

Dip is measured from the horizontal, so inclination = 90° − dip with dip counted
positive downward. Tables use either sign for "down": ``--dip-sign down`` says a positive
dip points down, ``up`` that a negative one does. Where neither the option nor the file
says, dips that all have one sign are taken as pointing down (a note says so); mixed
signs leave it open and are refused. Sentinels such as 90000 or −999 mean no data.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..units import LENGTH_M, length_unit
from .delimited import Table, find_table
from .survey import Imported, finish, resolve_north, resolve_unit

SENTINELS = (90000.0, -90000.0, 9999.0, -999.0, -9999.0, -99999.0, 99999.0, -99.0, 1e30, -1e30)
COLLAR_ALIASES = {
    "hole": ("HOLEID", "HOLE ID", "HOLE", "BHID", "HOLE_ID", "DHID"),
    "east": ("X", "EAST", "EASTING", "XCOLLAR", "X COLLAR", "LOCATIONX"),
    "north": ("Y", "NORTH", "NORTHING", "YCOLLAR", "Y COLLAR", "LOCATIONY"),
    "elev": ("Z", "RL", "ELEV", "ELEVATION", "ZCOLLAR", "Z COLLAR", "LOCATIONZ"),
}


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
    for name in names:
        rows = np.array([h == name for h in holes]) & ~nodata
        if rows.sum() < 2:
            notes.append(f"hole {name}: fewer than two stations with data, left out")
            continue
        survey = finish(
            source,
            md[rows],
            unit,
            inc[rows],
            azi[rows],
            lines[rows],
            {},
            {"md_m": table.header.cells[table.header.columns["md"]].strip()},
        )
        out[name] = Imported(
            survey, resolve_north(stated, north, source), list(notes), {"hole": name}, {}, unit
        )
    if not out:
        raise InputError("no hole has two stations with data", source)
    return out


def read_collars(
    path: str | Path, depth_unit: str | None = None
) -> dict[str, tuple[float, float, float]]:
    """Collar easting, northing, elevation per hole, in metres."""
    source = str(path)
    lines = Path(path).read_text(encoding="utf-8-sig", errors="replace").splitlines()
    for number, line in enumerate(lines, start=1):
        delim = next((d for d in (",", ";", "\t") if d in line), None)
        cells = [c.strip().strip('"') for c in (line.split(delim) if delim else line.split())]
        keys = [
            re.sub(r"[\s_.]+", " ", re.sub(r"\s*[\[(].*$", "", c)).upper().strip() for c in cells
        ]
        cols = {}
        for role, aliases in COLLAR_ALIASES.items():
            ks = [
                k for k, key in enumerate(keys) if key in aliases or key.replace(" ", "") in aliases
            ]
            if ks:
                cols[role] = ks[0]
        if len(cols) == 4:
            unit = (
                next(
                    (
                        length_unit(u)
                        for u in re.findall(r"[\[(]\s*([^\])]+?)\s*[\])]", line)
                        if length_unit(u)
                    ),
                    None,
                )
                or depth_unit
                or "m"
            )
            out = {}
            for k, row in enumerate(lines[number:], start=number + 1):
                if not row.strip() or row.lstrip().startswith("#"):
                    continue
                parts = [c.strip().strip('"') for c in (row.split(delim) if delim else row.split())]
                try:
                    out[parts[cols["hole"]]] = tuple(
                        float(parts[cols[r]]) * LENGTH_M[unit] for r in ("east", "north", "elev")
                    )
                except (ValueError, IndexError):
                    raise InputError("not a number", source, k) from None
            return out
    raise InputError("no header naming hole id, easting (X), northing (Y), elevation (Z)", source)
