"""Mining export: a collar table and a downhole survey table, as mining packages import them.

``FILE_collar.csv``: hole_id, easting, northing, elevation, total depth, CRS, north
reference, convergence, dip sign. ``FILE_survey.csv``: hole_id, depth, dip, azimuth, with dip
from the horizontal, ``inc − 90`` (negative down, the default) or ``90 − inc``
(positive down). Depths and elevation are in metres (a listing in feet is converted);
easting and northing are in the CRS's unit, as the meta file gives them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..tables import write_table
from .listing import Listing
from .metadata import UNKNOWN

DIP_SIGNS = ("negative-down", "positive-down")


@dataclass(frozen=True)
class Collar:
    """Where the hole starts: easting and northing in the CRS's unit, elevation in metres."""

    easting: float
    northing: float
    elevation_m: float | None
    crs: str


def dip_deg(inc_deg: NDArray, sign: str) -> NDArray:
    """Dip from the horizontal: inc − 90 (down is negative) or 90 − inc (down is positive)."""
    if sign not in DIP_SIGNS:
        raise ValueError(f"dip sign must be one of {DIP_SIGNS}, got {sign!r}")
    dip = np.asarray(inc_deg, dtype=float) - 90.0
    return dip if sign == "negative-down" else -dip


def collar_of(
    listing: Listing,
    easting: float | None = None,
    northing: float | None = None,
    elevation_m: float | None = None,
) -> Collar:
    """The collar from the options, else the meta file's surface location and datum.

    Without a surface location the collar is the local origin (0, 0) and the CRS says so.
    """
    meta = listing.meta
    loc = meta.surface_location or {}
    e = easting if easting is not None else loc.get("easting")
    n = northing if northing is not None else loc.get("northing")
    if elevation_m is None:
        elevation_m = meta.datum_elevation_m
    if e is None or n is None:
        return Collar(0.0, 0.0, elevation_m, "local: east and north of the collar")
    return Collar(float(e), float(n), elevation_m, meta.crs or UNKNOWN)


def mining_paths(path: str | Path) -> tuple[Path, Path]:
    """FILE_collar.csv and FILE_survey.csv for an output FILE (its suffix dropped)."""
    path = Path(path)
    stem = path.with_suffix("") if path.suffix.lower() == ".csv" else path
    return stem.with_name(stem.name + "_collar.csv"), stem.with_name(stem.name + "_survey.csv")


def write_mining(
    path: str | Path, listing: Listing, hole_id: str, collar: Collar, dip_sign: str
) -> list[Path]:
    """Write the collar and survey tables atomically (depths in metres); return their paths."""
    collar_path, survey_path = mining_paths(path)
    north = {"true": "true_north", "grid": "grid_north"}.get(listing.meta.north_reference, UNKNOWN)
    conv = listing.meta.convergence_deg
    md_m = listing["md"] * listing.to_m
    write_table(
        collar_path,
        {
            "hole_id": [hole_id],
            "easting": [collar.easting],
            "northing": [collar.northing],
            "elevation_m": ["" if collar.elevation_m is None else collar.elevation_m],
            "total_depth_m": [float(md_m[-1])],
            "crs": [collar.crs],
            "azi_ref": [north],
            "convergence_deg": ["" if conv is None else conv],
            "dip_sign": [dip_sign],
        },
        {"easting": ".3f", "northing": ".3f", "elevation_m": ".3f", "total_depth_m": ".3f"},
    )
    write_table(
        survey_path,
        {
            "hole_id": [hole_id] * len(listing),
            "depth_m": list(md_m),
            "dip_deg": list(dip_deg(listing["inc"], dip_sign)),
            "azimuth_deg": list(listing["azi"]),
        },
        {"depth_m": ".3f", "dip_deg": ".4f", "azimuth_deg": ".4f"},
    )
    return [collar_path, survey_path]
