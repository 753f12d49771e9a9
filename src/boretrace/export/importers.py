"""Survey import: MD, inclination, azimuth (+ gtf, time, temperature) from CSV, TXT or LAS.

Reads boretrace's own exports back (CSV listing or survey, printed TXT listing, LAS
survey) and plain third-party LAS survey files with MD/INC/AZI-like mnemonics. Every
reader ends in :func:`trajectory.survey.make_survey`, so the checks and messages are the
survey's own; depths in feet become metres.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import lasio
import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..tables import Column, format_time, parse_time, read_table, write_table
from ..trajectory.survey import Survey, make_survey
from .las import iso_times
from .listing import AZI_REFS, FOOT_M, LENGTH_UNITS, fields_for, listing_unit, read_meta
from .listing import meta_path as sidecar_path

FORMATS = ("csv", "txt", "las")
ALIASES = {
    "md": ("DEPT", "DEPTH", "MD"),
    "inc": ("INC", "INCL", "DEVI", "INCLINATION"),
    "azi": ("AZI", "AZIM", "HAZI", "AZIMUTH"),
    "gtf": ("GTF",),
    "time": ("TIME",),
    "temp": ("TEMP",),
}
"""Mnemonics (LAS) and column titles (TXT) taken for each survey quantity, any case."""

UNIT_WORDS = {"m": "m", "meter": "m", "meters": "m", "metre": "m", "metres": "m"}
UNIT_WORDS |= {"f": "ft", "ft": "ft", "feet": "ft", "foot": "ft"}
NORTH_WORDS = {"true": "true", "true north": "true", "grid": "grid", "grid north": "grid"}


@dataclass(frozen=True)
class Imported:
    """A survey read from a file, and the north reference its azimuths use."""

    survey: Survey
    north_reference: str  # "true", "grid" or "unknown"


def detect_format(path: str | Path, fmt: str | None) -> str:
    """The format from ``--format`` or the file extension."""
    if fmt is not None:
        return fmt
    ext = Path(path).suffix.lower().lstrip(".")
    if ext not in FORMATS:
        raise InputError(
            f"cannot tell the format from the extension {Path(path).suffix!r}; "
            f"give --format {'|'.join(FORMATS)}",
            "--format",
        )
    return ext


def import_survey(
    path: str | Path, fmt: str | None = None, depth_unit: str | None = None
) -> Imported:
    """Read a survey from ``path``; ``depth_unit`` is used only where the file states none."""
    if not Path(path).is_file():
        raise InputError("file not found", str(path))
    reader = {"csv": read_csv_survey, "txt": read_txt_survey, "las": read_las_survey}
    return reader[detect_format(path, fmt)](path, depth_unit)


def _unit(text: str | None) -> str | None:
    return UNIT_WORDS.get((text or "").strip().strip("()").lower())


def _finish(
    source: str,
    md: NDArray,
    unit: str,
    inc: NDArray,
    azi: NDArray,
    lines: NDArray,
    extras: dict[str, NDArray],
    names: dict[str, str],
) -> Survey:
    """make_survey on metres, with its field names replaced by the file's own."""
    md_m = np.asarray(md, dtype=float) * (FOOT_M if unit == "ft" else 1.0)
    try:
        return make_survey(source, md_m, inc, azi, lines, extras)
    except InputError as exc:
        field = names.get(exc.field or "", exc.field)
        message = exc.message + (" (depths converted from ft to m)" if unit == "ft" else "")
        raise InputError(message, exc.source, exc.line, field) from None


# --- CSV -------------------------------------------------------------------------------


def read_csv_survey(path: str | Path, depth_unit: str | None = None) -> Imported:
    """A survey or listing CSV (``md_m`` or ``md_ft``, ``inc_deg``, ``azi_deg`` + extras)."""
    del depth_unit  # the column name states the unit
    source = str(path)
    unit = listing_unit(path)
    fields = {f.role: f for f in fields_for(unit)}
    schema = (
        Column(fields["md"].name),
        Column("inc_deg"),
        Column("azi_deg"),
        Column("gtf_deg", optional=True),
        Column("time", "time", optional=True),
        Column("temp_c", optional=True),
        Column("azi_ref", "choice", tuple(AZI_REFS), optional=True),
    )
    table = read_table(path, schema)
    north = read_meta(sidecar_path(path)).north_reference
    if table.has("azi_ref"):
        refs = {AZI_REFS[str(r)] for r in table["azi_ref"]}
        if len(refs) > 1:
            raise InputError("azi_ref changes within the file", source, field="azi_ref")
        column_north = refs.pop()
        if north not in ("unknown", column_north):
            raise InputError(
                f"azi_ref says {column_north} north but the meta file says {north} north",
                source,
                field="azi_ref",
            )
        north = column_north
    extras = {c: table[c] for c in ("gtf_deg", "time", "temp_c") if table.has(c)}
    survey = _finish(
        source,
        table[fields["md"].name],
        unit,
        table["inc_deg"],
        table["azi_deg"],
        table.lines,
        extras,
        {"md_m": fields["md"].name},
    )
    return Imported(survey, north)


# --- TXT -------------------------------------------------------------------------------


def _role_of(token: str) -> str | None:
    upper = token.upper()
    return next((role for role, names in ALIASES.items() if upper in names), None)


def read_txt_survey(path: str | Path, depth_unit: str | None = None) -> Imported:
    """The printed listing of ``boretrace export --format txt`` or a similar text table.

    The table header is the first line naming MD, INC and AZI; a line of ``(unit)``
    entries may follow, then dashes; ``Label : value`` lines above it give the length
    unit and the north reference.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the file: {exc}", source) from None
    lines = text.splitlines()
    header: dict[str, str] = {}
    for number, line in enumerate(lines, start=1):
        tokens = line.split()
        roles = [_role_of(t) for t in tokens]
        if {"md", "inc", "azi"} <= set(roles):
            return _txt_table(source, lines, number, tokens, roles, header, depth_unit)
        label, colon, value = line.partition(":")
        if colon:
            header[label.strip().lower()] = value.strip()
    raise InputError("no table header naming MD, INC and AZI", source)


def _txt_table(
    source: str,
    lines: list[str],
    number: int,
    titles: list[str],
    roles: list[str | None],
    header: dict[str, str],
    depth_unit: str | None,
) -> Imported:
    units: list[str] = [""] * len(titles)
    start = number
    if start < len(lines) and re.fullmatch(r"(\s*\([^()\s]*\))+\s*", lines[start]):
        units = lines[start].split()
        if len(units) != len(titles):
            raise InputError(
                f"units row has {len(units)} entries, the header has {len(titles)}",
                source,
                start + 1,
            )
        start += 1
    if start < len(lines) and re.fullmatch(r"\s*-+\s*", lines[start]):
        start += 1
    md_col = roles.index("md")
    unit = _unit(units[md_col]) or _unit(header.get("length unit")) or depth_unit
    if unit not in LENGTH_UNITS:
        raise InputError(
            "the depth unit is not stated: give --depth-unit m|ft", source, number, titles[md_col]
        )
    rows: list[list[str]] = []
    row_lines: list[int] = []
    for k, line in enumerate(lines[start:], start=start + 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cells = line.split()
        if len(cells) != len(titles):
            raise InputError(
                f"row has {len(cells)} fields, the header has {len(titles)}", source, k
            )
        rows.append(cells)
        row_lines.append(k)
    if not rows:
        raise InputError("no data rows after the table header", source, number)
    columns = {role: col for col, role in enumerate(roles) if role is not None}
    values = {
        role: _txt_column(source, rows, row_lines, col, titles[col], role)
        for role, col in columns.items()
    }
    extras = {
        name: values[role]
        for role, name in (("gtf", "gtf_deg"), ("time", "time"), ("temp", "temp_c"))
        if role in values
    }
    north = NORTH_WORDS.get(header.get("north reference", "").lower(), "unknown")
    names = {
        "md_m": titles[md_col],
        "inc_deg": titles[columns["inc"]],
        "azi_deg": titles[columns["azi"]],
    }
    survey = _finish(
        source, values["md"], unit, values["inc"], values["azi"], np.array(row_lines), extras, names
    )
    return Imported(survey, north)


def _txt_column(
    source: str, rows: list[list[str]], lines: list[int], col: int, title: str, role: str
) -> NDArray:
    out: list[object] = []
    for row, line in zip(rows, lines, strict=True):
        text = row[col]
        try:
            out.append(format_time(parse_time(text)) if role == "time" else float(text))
        except ValueError:
            kind = "an ISO 8601 time" if role == "time" else "a number"
            raise InputError(f"not {kind}: {text!r}", source, line, title) from None
    return np.asarray(out, dtype=object if role == "time" else float)


# --- LAS -------------------------------------------------------------------------------


def _las_lines(text: str, rows: int) -> NDArray:
    """Physical line of each data row (one row per line, as WRAP NO files have)."""
    lines = text.splitlines()
    start = next((k for k, line in enumerate(lines) if line.lstrip().upper().startswith("~A")), 0)
    data = [
        k + 1
        for k, line in enumerate(lines[start + 1 :], start=start + 1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    return np.array(data[:rows] if len(data) >= rows else [start + 1] * rows)


def _curve(las: lasio.LASFile, role: str) -> lasio.CurveItem | None:
    for curve in las.curves:
        if curve.mnemonic.upper() in ALIASES[role]:
            return curve
    return None


def read_las_survey(path: str | Path, depth_unit: str | None = None) -> Imported:
    """A LAS 2.0 survey: the MD curve (DEPT/DEPTH/MD), INC/INCL/DEVI and AZI/AZIM/HAZI."""
    source = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")
        las = lasio.read(text, ignore_header_errors=False)
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc}", source) from None
    except Exception as exc:  # lasio raises many types on malformed files
        raise InputError(f"not a readable LAS file: {exc}", source) from None
    found = {role: _curve(las, role) for role in ALIASES}
    for role, label in (("md", "MD (DEPT, DEPTH or MD)"), ("inc", "INC"), ("azi", "AZI")):
        if found[role] is None:
            raise InputError(f"no {label} curve in ~Curve", source, field=ALIASES[role][0])
    md_curve = found["md"]
    unit = _unit(md_curve.unit) or _unit(las.well["STRT"].unit if "STRT" in las.well else "")
    unit = unit or depth_unit
    if unit not in LENGTH_UNITS:
        raise InputError(
            f"depth unit {md_curve.unit!r} is not m or ft: give --depth-unit m|ft",
            source,
            field=md_curve.mnemonic,
        )
    lines = _las_lines(text, len(las[md_curve.mnemonic]))
    data = {
        role: np.asarray(las[c.mnemonic], dtype=float) for role, c in found.items() if c is not None
    }
    for role, values in data.items():
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size and role in ("md", "inc", "azi"):
            raise InputError(
                "missing value (NULL)", source, int(lines[bad[0]]), found[role].mnemonic
            )
    extras: dict[str, NDArray] = {}
    if "gtf" in data and np.all(np.isfinite(data["gtf"])):
        extras["gtf_deg"] = data["gtf"]
    if "time" in data and np.all(np.isfinite(data["time"])):
        extras["time"] = np.asarray(iso_times(data["time"]), dtype=object)
    if "temp" in data and np.all(np.isfinite(data["temp"])):
        extras["temp_c"] = data["temp"]
    names = {"md_m": md_curve.mnemonic, "inc_deg": found["inc"].mnemonic}
    names["azi_deg"] = found["azi"].mnemonic
    north = "unknown"
    if "NREF" in las.params:
        north = NORTH_WORDS.get(str(las.params["NREF"].value).strip().lower(), "unknown")
    survey = _finish(source, data["md"], unit, data["inc"], data["azi"], lines, extras, names)
    return Imported(survey, north)


# --- output ----------------------------------------------------------------------------

SURVEY_FORMATS = {"md_m": ".4f", "inc_deg": ".5f", "azi_deg": ".5f", "gtf_deg": ".5f"}


def write_survey_csv(path: str | Path, imported: Imported) -> None:
    """survey.csv: ``md_m,inc_deg,azi_deg`` + the extras found + ``azi_ref`` when known."""
    survey = imported.survey
    columns: dict[str, list[object]] = {
        "md_m": list(survey.md_m),
        "inc_deg": list(survey.inc_deg),
        "azi_deg": list(survey.azi_deg),
    }
    for name in ("gtf_deg", "time", "temp_c"):
        if name in survey.extras:
            columns[name] = list(survey.extras[name])
    if imported.north_reference != "unknown":
        columns["azi_ref"] = [f"{imported.north_reference}_north"] * len(survey)
    write_table(path, columns, SURVEY_FORMATS)
