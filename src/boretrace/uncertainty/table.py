"""The covariance CSV (``boretrace uncertainty``'s output) and the per-term table.

One row per station, in metres and m² or, with ``unit`` ``ft``/``usft``, in that foot
and its square (the column names say which: ``md_ft``, ``nn_ft2``): NEV covariance,
HLA covariance, the horizontal ellipse at ``confidence`` and the vertical 1σ. Beside it
``cov.csv.meta.json`` states what the numbers are: the model, the tie-on and its
covariance, the axes' north, units and confidence. The per-term file has one row per
station and term with that term's NEV covariance.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..fileio import atomic_open
from ..tables import write_table
from ..trajectory.listing import meta_path
from ..units import LENGTH_M
from .ellipse import hla_covariance, horizontal_ellipse
from .propagate import COMPONENTS, Covariance

if TYPE_CHECKING:
    from ..earth import Site
    from ..trajectory.compute import TieOn
    from .model import ToolModel

_HLA = ("hh", "ll", "aa", "hl", "ha", "la")


def covariance_column_names(unit: str = "m") -> tuple[str, ...]:
    """The covariance CSV's columns for length ``unit`` (a key of ``units.LENGTH_M``)."""
    return (
        f"md_{unit}",
        *(f"{c}_{unit}2" for c in (*COMPONENTS, *_HLA)),
        f"semi_major_{unit}",
        f"semi_minor_{unit}",
        "major_azi_deg",
        f"sigma_vertical_{unit}",
        "confidence",
    )


def term_column_names(unit: str = "m") -> tuple[str, ...]:
    """The per-term CSV's columns for length ``unit``."""
    return (f"md_{unit}", "term", "propagation", *(f"{c}_{unit}2" for c in COMPONENTS))


COVARIANCE_COLUMNS = covariance_column_names()
TERM_COLUMNS = term_column_names()


def covariance_columns(
    cov: Covariance, confidence: float, unit: str = "m"
) -> dict[str, np.ndarray]:
    """The columns of the covariance CSV, in :func:`covariance_column_names` order."""
    scale = LENGTH_M[unit]
    nev = cov.nev
    hla = hla_covariance(nev, cov.inc_rad, cov.azi_rad)
    ellipse = horizontal_ellipse(nev, confidence)
    values = [
        cov.md_m / scale,
        *(nev[:, k] / scale**2 for k in range(6)),
        *(hla[:, k] / scale**2 for k in range(6)),
        ellipse["semi_major_m"] / scale,
        ellipse["semi_minor_m"] / scale,
        ellipse["major_azi_deg"],
        np.sqrt(np.maximum(nev[:, 2], 0.0)) / scale,
        np.full(len(cov.md_m), float(confidence)),
    ]
    return dict(zip(covariance_column_names(unit), values, strict=True))


def term_columns(cov: Covariance, unit: str = "m") -> dict[str, np.ndarray]:
    """Per-term NEV covariance, one row per station and term (station-major order)."""
    if cov.per_term is None:
        raise ValueError("the covariance was computed without per-term values")
    scale = LENGTH_M[unit]
    n, t = len(cov.md_m), len(cov.names)
    per = np.swapaxes(cov.per_term, 0, 1).reshape(n * t, 6) / scale**2
    values = [
        np.repeat(cov.md_m / scale, t),
        np.tile(np.asarray(cov.names, dtype=object), n),
        np.tile(np.asarray(cov.modes, dtype=object), n),
        *(per[:, k] for k in range(6)),
    ]
    return dict(zip(term_column_names(unit), values, strict=True))


def covariance_file_meta(
    model: ToolModel,
    site: Site,
    tie: TieOn,
    rule: str,
    cov: Covariance,
    confidence: float,
    unit: str = "m",
) -> dict[str, Any]:
    """What the covariance file's numbers are: the meta sidecar's content."""
    tie_on: dict[str, Any] = {**tie.as_dict(), "rule": rule}
    tie_on["covariance_m2"] = (
        None
        if cov.tie_on_nev is None
        else dict(zip(COMPONENTS, cov.tie_on_nev.tolist(), strict=True))
    )
    tie_on["first_course"] = "propagated as part of the survey"
    return {
        "model": model.name,
        "model_file": Path(str(model.source)).name,
        "tie_on_rule_of_model": model.tie_on,
        "axes": "north, east, vertical (down); true north",
        "north_reference": "true",
        "latitude_deg": site.latitude_deg,
        "length_unit": unit,
        "covariance": "1 sigma",
        "ellipse_confidence": confidence,
        "ellipse": "horizontal (NE) error ellipse, 2-D chi-square scaling",
        "tie_on": tie_on,
    }


def write_covariance(
    path: str | Path,
    cov: Covariance,
    confidence: float,
    unit: str = "m",
    meta: dict[str, Any] | None = None,
) -> None:
    """Write the covariance CSV atomically (lengths in ``unit``: m, ft or usft) and,
    given ``meta``, its sidecar; neither is left behind if either fails."""
    if meta is None:
        write_table(path, covariance_columns(cov, confidence, unit))
        return
    with atomic_open(meta_path(path)) as handle:
        json.dump(meta, handle, indent=2)
        handle.write("\n")
        write_table(path, covariance_columns(cov, confidence, unit))


def write_terms(path: str | Path, cov: Covariance, unit: str = "m") -> None:
    """Write the per-term covariance CSV atomically (lengths in ``unit``)."""
    write_table(path, term_columns(cov, unit))
