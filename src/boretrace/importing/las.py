"""Surveys in LAS 1.2, 2.0 and 3.0 files: directional surveys and wireline logs that carry
deviation curves (read with lasio; LAS 3.0's definition/data sections as lasio reads
them). The depth unit is the index curve's (or STRT's), the north reference NREF or an
azimuth curve's description; a log recorded upward is put in MD order, with a note."""

from __future__ import annotations

from pathlib import Path

import lasio
import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..export.las import iso_times
from ..units import LENGTH_M, length_unit
from .delimited import read_text
from .roles import ALIASES, north_of, role_of
from .survey import Imported, finish, resolve_north, resolve_unit

_WORDS = {"true": "true", "grid": "grid", "magnetic": "magnetic", "mag": "magnetic"}


def _data_lines(text: str, rows: int) -> NDArray:
    """Physical line of each data row (one row per line, as unwrapped files have)."""
    lines = text.splitlines()
    start = next(
        (
            k
            for k, line in enumerate(lines)
            if line.lstrip().upper().startswith(("~A", "~LOG_DATA"))
        ),
        0,
    )
    data = [
        k + 1
        for k, line in enumerate(lines[start + 1 :], start=start + 1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    return np.array(data[:rows] if len(data) >= rows else [start + 1] * rows)


def _curves(las: lasio.LASFile, overrides: dict[str, str]) -> dict[str, lasio.CurveItem]:
    found: dict[str, list[lasio.CurveItem]] = {}
    for k, curve in enumerate(las.curves):
        role = role_of(curve.mnemonic) or role_of(curve.descr or "")
        if k == 0 and role is None and curve.mnemonic.upper() in ("DEPT", "DEPTH", "INDEX"):
            role = "md"
        if role is not None:
            found.setdefault(role, []).append(curve)
    out = {role: curves[0] for role, curves in found.items()}
    for role, name in overrides.items():
        match = [c for c in las.curves if c.mnemonic.upper() == name.upper()]
        if not match:
            raise InputError(f"no curve {name!r} in ~Curve", "--columns")
        out[role] = match[0]
    for role in ("inc", "azi"):
        if role not in overrides and len(found.get(role, [])) > 1:
            names = ", ".join(c.mnemonic for c in found[role])
            raise InputError(
                f"several curves could be {role}: {names}: give --columns {role}=NAME",
                "--columns",
            )
    return out


def read_las(
    path: str | Path,
    overrides: dict[str, str],
    depth_unit: str | None = None,
    north: str | None = None,
) -> Imported:
    """A survey from a LAS file's MD, inclination and azimuth curves."""
    source = str(path)
    text = read_text(path)
    try:
        las = lasio.read(text, ignore_header_errors=False)
    except Exception as exc:  # lasio raises many types on malformed files
        raise InputError(f"not a readable LAS file: {exc}", source) from None
    found = _curves(las, overrides)
    missing = [r for r in ("md", "inc", "azi") if r not in found]
    if missing:
        have = ", ".join(c.mnemonic for c in las.curves) or "none"
        accepted = "; ".join(f"{r}: {', '.join(ALIASES[r][:8])}" for r in missing)
        raise InputError(
            f"no survey curves: {'/'.join(missing)} missing (curves: {have}; names taken: "
            f"{accepted}); give --columns",
            source,
        )
    md_curve = found["md"]
    strt = las.well["STRT"].unit if "STRT" in las.well else None
    unit = length_unit(md_curve.unit) or length_unit(strt)
    unit = resolve_unit(
        unit, depth_unit, source, None, md_curve.mnemonic, [u for u in (md_curve.unit, strt) if u]
    )
    rows = len(las[md_curve.mnemonic])
    lines = _data_lines(text, rows)
    data = {
        role: np.asarray(las[c.mnemonic], dtype=float)
        for role, c in found.items()
        if role not in ("hole", "dip")
    }
    notes: list[str] = []
    keep = np.ones(rows, dtype=bool)
    for role in ("md", "inc", "azi"):
        keep &= np.isfinite(data[role])
    if not keep.any():
        raise InputError("no row has MD, inclination and azimuth", source, field=md_curve.mnemonic)
    if not keep.all():
        notes.append(
            f"{int((~keep).sum())} rows without MD, inclination or azimuth (NULL) left out"
        )
    order = np.flatnonzero(keep)
    md = data["md"][order]
    if len(md) > 1 and np.all(np.diff(md) < 0):
        order = order[::-1]
        notes.append("the log was recorded upward: stations put in MD order")
    extras: dict[str, NDArray] = {}
    if "gtf" in data and np.all(np.isfinite(data["gtf"][order])):
        extras["gtf_deg"] = data["gtf"][order]
    if "time" in data and np.all(np.isfinite(data["time"][order])):
        extras["time"] = np.asarray(iso_times(data["time"][order]), dtype=object)
    if "temp" in data and np.all(np.isfinite(data["temp"][order])):
        extras["temp_c"] = data["temp"][order]
    names = {
        "md_m": md_curve.mnemonic,
        "inc_deg": found["inc"].mnemonic,
        "azi_deg": found["azi"].mnemonic,
    }
    stated = None
    if "NREF" in las.params:
        stated = _WORDS.get(str(las.params["NREF"].value).strip().lower().split(" ")[0])
    stated = stated or north_of(found["azi"].mnemonic, found["azi"].descr)
    survey = finish(
        source,
        data["md"][order],
        unit,
        data["inc"][order],
        data["azi"][order],
        lines[order],
        extras,
        names,
    )
    positions = {r: data[r][order] * LENGTH_M[unit] for r in ("tvd", "north", "east") if r in data}
    well = {
        k: str(las.well[k].value) for k in ("WELL", "UWI") if k in las.well and las.well[k].value
    }
    return Imported(survey, resolve_north(stated, north, source), notes, well, positions, unit)
