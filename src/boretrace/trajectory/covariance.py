"""The position-uncertainty columns of a trajectory listing: the 1σ NEV covariance of each
row in the listing's axes and length unit, and the error ellipse at a confidence level.

The uncertainty engine gives covariance in true-north NEV axes, m². A listing may be in
grid north and may scale its horizontal offsets by the grid scale factor; the covariance
is turned and scaled the same way, so that NN, EE and NE belong to the listing's own
north and east and the ellipse's major-axis azimuth is in the listing's north reference.
The horizontal ellipse is ``uncertainty.ellipse.horizontal_ellipse`` of that covariance
(2-D quantile, k = 2.448 at 95 %); the vertical half-height is the 1-D two-sided interval
of TVD at the same confidence (k = 1.960 at 95 %).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ndtri

from ..uncertainty.ellipse import chi2_2d_scale, horizontal_ellipse
from ..units import LENGTH_M

COMPONENTS = ("nn", "ee", "vv", "ne", "nv", "ev")
"""The six distinct covariance components, in the uncertainty engine's order."""
PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))
"""Matrix indices of the six components."""
MD_TOLERANCE_M = 1e-6
"""How close a covariance row's MD must be to a listing row's MD, metres."""


def vertical_scale(confidence: float) -> float:
    """Half-width multiplier k of a 1-D normal interval at ``confidence``: P(|x| ≤ kσ) = p."""
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence!r}")
    return float(ndtri(0.5 + 0.5 * confidence))


def to_listing_axes(nev6: ArrayLike, rotation_deg: float, scale: float = 1.0) -> NDArray:
    """Covariance (n, 6) in true-north NEV → the listing's axes: horizontal axes turned by
    ``rotation_deg`` (listing azimuth − true azimuth) and scaled by ``scale``, C' = R C Rᵀ."""
    c = np.asarray(nev6, dtype=float)
    a = np.radians(rotation_deg)
    # a direction at true azimuth θ lies at θ + a in the listing's north:
    # n' = n cos a − e sin a, e' = n sin a + e cos a
    t = np.eye(3)
    t[:2, :2] = scale * np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    full = np.empty((len(c), 3, 3))
    for k, (i, j) in enumerate(PAIRS):
        full[:, i, j] = full[:, j, i] = c[:, k]
    out = t @ full @ t.T
    return np.stack([out[:, i, j] for i, j in PAIRS], axis=1)


def matched_rows(cov_md_m: ArrayLike, listing_md_m: ArrayLike) -> NDArray:
    """Index of the covariance row at each listing row's MD; ValueError naming the first
    listing MD that has none (a covariance is known at stations, never made up between)."""
    cov_md = np.asarray(cov_md_m, dtype=float)
    md = np.asarray(listing_md_m, dtype=float)
    k = np.clip(np.searchsorted(cov_md, md), 0, len(cov_md) - 1)
    left = np.clip(k - 1, 0, len(cov_md) - 1)
    k = np.where(np.abs(cov_md[left] - md) < np.abs(cov_md[k] - md), left, k)
    missing = np.flatnonzero(np.abs(cov_md[k] - md) > MD_TOLERANCE_M)
    if missing.size:
        raise ValueError(f"no covariance at MD {md[missing[0]]:g} m")
    return k


def covariance_columns(nev6: ArrayLike, confidence: float, unit: str = "m") -> dict[str, NDArray]:
    """Listing columns from covariance (n, 6) in the listing's axes, m²: ``nn_m2`` …
    ``ev_m2`` (1σ), ``semi_major_m``, ``semi_minor_m``, ``major_azi_deg`` (0–180, listing
    north), ``vertical_half_m`` at ``confidence``; lengths in ``unit`` (m, ft, usft)."""
    c = np.asarray(nev6, dtype=float)
    length = LENGTH_M[unit]
    ellipse = horizontal_ellipse(c, confidence)
    out = {f"{name}_{unit}2": c[:, k] / length**2 for k, name in enumerate(COMPONENTS)}
    out[f"semi_major_{unit}"] = ellipse["semi_major_m"] / length
    out[f"semi_minor_{unit}"] = ellipse["semi_minor_m"] / length
    out["major_azi_deg"] = ellipse["major_azi_deg"]
    sigma_v = np.sqrt(np.maximum(c[:, 2], 0.0))
    out[f"vertical_half_{unit}"] = vertical_scale(confidence) * sigma_v / length
    return out


def covariance_meta(
    model: str, confidence: float, inputs: dict[str, Any] | None = None
) -> dict[str, Any]:
    """The listing meta's ``covariance`` block: the model, the confidence, what the columns
    mean, and ``inputs`` (site, tie-on rule, … as the caller knows them)."""
    return {
        "model": model,
        "confidence": confidence,
        "covariance": "1 sigma, listing north/east/vertical axes, length unit squared",
        "horizontal_ellipse": f"2-D, k = {chi2_2d_scale(confidence):.4f} sigma",
        "vertical_half_height": f"1-D two-sided, k = {vertical_scale(confidence):.4f} sigma",
        **(inputs or {}),
    }


def with_covariance(
    table: dict[str, Any], nev6: ArrayLike, confidence: float, unit: str = "m"
) -> dict[str, Any]:
    """The listing ``table`` with the uncertainty columns of ``nev6`` (listing axes, m²,
    one row per listing row) added before ``azi_ref``."""
    out = {name: col for name, col in table.items() if name != "azi_ref"}
    out |= covariance_columns(nev6, confidence, unit)
    if "azi_ref" in table:
        out["azi_ref"] = table["azi_ref"]
    return out
