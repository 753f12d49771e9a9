"""Cell text shared by the printed exports (TXT, HTML): fixed decimals per quantity."""

from __future__ import annotations

from .listing import Field

DECIMALS = {
    "md": 2,
    "inc": 3,
    "azi": 3,
    "gtf": 3,
    "closure_azi": 3,
    "dls": 3,
    "build": 3,
    "turn": 3,
    "temp": 2,
}
"""Decimals printed per role; lengths not named here get 3 (millimetres)."""


def cell(f: Field, value: object) -> str:
    """One value as printed: numbers with the role's decimals, text as it is."""
    if f.kind != "float":
        return str(value)
    return f"{float(value):.{DECIMALS.get(f.role, 3)}f}"  # type: ignore[arg-type]
