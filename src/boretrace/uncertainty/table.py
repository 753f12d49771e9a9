"""The covariance CSV (``boretrace uncertainty``'s output) and the per-term table.

One row per station, metres and m²: NEV covariance, HLA covariance, the horizontal
ellipse at ``confidence`` and the vertical 1σ. The per-term file has one row per
station and term with that term's NEV covariance.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..tables import write_table
from .ellipse import hla_covariance, horizontal_ellipse
from .propagate import COMPONENTS, Covariance

COVARIANCE_COLUMNS = (
    "md_m",
    *(f"{c}_m2" for c in COMPONENTS),
    *(f"{c}_m2" for c in ("hh", "ll", "aa", "hl", "ha", "la")),
    "semi_major_m",
    "semi_minor_m",
    "major_azi_deg",
    "sigma_vertical_m",
    "confidence",
)
TERM_COLUMNS = ("md_m", "term", "propagation", *(f"{c}_m2" for c in COMPONENTS))


def covariance_columns(cov: Covariance, confidence: float) -> dict[str, np.ndarray]:
    """The columns of the covariance CSV, in :data:`COVARIANCE_COLUMNS` order."""
    nev = cov.nev
    hla = hla_covariance(nev, cov.inc_rad, cov.azi_rad)
    ellipse = horizontal_ellipse(nev, confidence)
    columns: dict[str, np.ndarray] = {"md_m": cov.md_m}
    columns.update({f"{c}_m2": nev[:, k] for k, c in enumerate(COMPONENTS)})
    columns.update(
        {f"{c}_m2": hla[:, k] for k, c in enumerate(("hh", "ll", "aa", "hl", "ha", "la"))}
    )
    columns.update(ellipse)
    columns["sigma_vertical_m"] = np.sqrt(np.maximum(nev[:, 2], 0.0))
    columns["confidence"] = np.full(len(cov.md_m), float(confidence))
    return columns


def term_columns(cov: Covariance) -> dict[str, np.ndarray]:
    """Per-term NEV covariance, one row per station and term (station-major order)."""
    if cov.per_term is None:
        raise ValueError("the covariance was computed without per-term values")
    n, t = len(cov.md_m), len(cov.names)
    columns: dict[str, np.ndarray] = {
        "md_m": np.repeat(cov.md_m, t),
        "term": np.tile(np.asarray(cov.names, dtype=object), n),
        "propagation": np.tile(np.asarray(cov.modes, dtype=object), n),
    }
    per = np.swapaxes(cov.per_term, 0, 1).reshape(n * t, 6)
    columns.update({f"{c}_m2": per[:, k] for k, c in enumerate(COMPONENTS)})
    return columns


def write_covariance(path: str | Path, cov: Covariance, confidence: float) -> None:
    """Write the covariance CSV atomically."""
    write_table(path, covariance_columns(cov, confidence))


def write_terms(path: str | Path, cov: Covariance) -> None:
    """Write the per-term covariance CSV atomically."""
    write_table(path, term_columns(cov))
