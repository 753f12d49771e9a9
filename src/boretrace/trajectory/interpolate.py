"""Interpolation on the minimum-curvature arcs: at any MD, and at a TVD (every crossing).

Between two stations minimum curvature puts a circular arc of length L = ΔMD and
dogleg β, curvature κ = β/L, start tangent t1 and in-plane normal u (the unit vector
perpendicular to t1 towards t2). At a distance x past the upper station, with
φ = κx and h = φ/2,

    tangent  t(x) = cos φ · t1 + sin φ · u
    position p(x) = p1 + (2/κ) sin h · (cos h · t1 + sin h · u)

(2 sin h cos h = sin φ and 2 sin² h = 1 − cos φ, so nothing cancels for small φ).
This is exact on the arc: a point at the far station reproduces the kernel's station
position, and a survey re-computed from interpolated stations lies on the same arcs.
A straight interval is given the curvature 1e-200 /m, which turns both formulas into
the straight line to rounding without a branch.

At a TVD the vertical component of p(x) = target is, with τ = tan h, the quadratic
(u_v − D) τ² + t1_v τ − D = 0, D = κ (TVD − TVD1) / 2, solved in its stable form
on every interval, so a well that crosses a depth several times yields every crossing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .mincurve import minimum_curvature, unit_tangent

STRAIGHT_CURVATURE = 1e-200
"""Curvature (1/m) given to a straight interval, so one formula serves every interval."""

TOUCH = 1e-14
"""|discriminant| below which a TVD is touched at a turning point rather than crossed twice."""


@dataclass(frozen=True)
class Arcs:
    """The minimum-curvature arcs of a survey, set up once for many interpolations.

    Per station: ``md`` (n,) and ``pos`` (n, 3) NED. Per interval, one row of ``table``
    (n − 1, 12), so that one gather fetches all a query needs: start MD, κ/2, 2/κ,
    p1 (N, E, V), t1 (N, E, V) and u (N, E, V).
    """

    md: NDArray
    pos: NDArray
    table: NDArray


def arcs(
    md_m: ArrayLike, inc_deg: ArrayLike, azi_deg: ArrayLike, tie_ned_m: ArrayLike = (0, 0, 0)
) -> Arcs:
    """Set up the arcs of a survey whose first station sits at ``tie_ned_m``."""
    md = np.asarray(md_m, dtype=float)
    pos, beta = minimum_curvature(md, inc_deg, azi_deg, tie_ned_m)
    t = unit_tangent(inc_deg, azi_deg)
    t1, t2 = t[:-1], t[1:]
    # t2 − cos β t1 without cancellation, over sin β: the unit normal in the arc's plane.
    towards = (t2 - t1) + (2.0 * np.sin(0.5 * beta) ** 2)[:, None] * t1
    curved = beta > 0
    sin_beta = np.where(curved, np.sin(beta), 1.0)
    normal = np.where(curved[:, None], towards / sin_beta[:, None], 0.0)
    kappa = np.maximum(beta / np.diff(md), STRAIGHT_CURVATURE)
    table = np.column_stack([md[:-1], 0.5 * kappa, 2.0 / kappa, pos[:-1], t1, normal])
    return Arcs(md, pos, table)


def _interval_counts(md: NDArray, query_sorted: NDArray) -> NDArray:
    """How many sorted queries fall in each interval, md[k] ≤ q < md[k + 1] (the last
    includes TD)."""
    below = np.searchsorted(query_sorted, md[1:-1], side="left")
    return np.diff(below, prepend=0, append=len(query_sorted))


def _evaluate(arcs: Arcs, md_m: ArrayLike, angles: bool) -> tuple[NDArray, ...]:
    """Sort and check the queries, evaluate them in one compiled pass, restore their order."""
    query = np.asarray(md_m, dtype=float).ravel()
    if not np.all(np.isfinite(query)):
        raise ValueError("MD must be finite")
    order = None
    if np.any(query[1:] < query[:-1]):
        order = np.argsort(query, kind="stable")
        query = query[order]
    if query.size and not (arcs.md[0] <= query[0] and query[-1] <= arcs.md[-1]):
        raise ValueError(f"MD must lie within the survey, {arcs.md[0]:g} to {arcs.md[-1]:g} m")
    counts = _interval_counts(arcs.md, query)
    pos = np.empty((query.size, 3))
    tangent = np.empty((3, query.size if angles else 0))
    _arc_kernel(arcs.table, counts, query, pos, tangent, angles)
    out = [pos]
    if angles:
        north, east, down = tangent
        inc = np.arctan2(np.sqrt(north * north + east * east), down)
        azi = np.arctan2(east, north)
        np.add(azi, 2.0 * np.pi, out=azi, where=azi < 0.0)
        out += [np.degrees(inc, out=inc), np.degrees(azi, out=azi)]
    if order is not None:
        for a in out:
            a[order] = a.copy()
    return tuple(out)


def position_at_md(arcs: Arcs, md_m: ArrayLike) -> NDArray:
    """Position (m, 3) NED at each MD, exactly on the arcs (any order, within the survey)."""
    return _evaluate(arcs, md_m, angles=False)[0]


def at_md(arcs: Arcs, md_m: ArrayLike) -> tuple[NDArray, NDArray, NDArray]:
    """Position (m, 3) NED, inclination and azimuth (deg) at each MD, exactly on the arcs.

    MDs may come in any order; each must lie within the survey, else ``ValueError``.
    """
    pos, inc, azi = _evaluate(arcs, md_m, angles=True)
    return pos, inc, azi


@numba.njit(cache=True, nogil=True)
def _arc_kernel(
    table: NDArray, counts: NDArray, md: NDArray, pos: NDArray, tangent: NDArray, angles: bool
) -> None:  # pragma: no cover - compiled; exercised through position_at_md / at_md
    """Positions (and unit tangents) of the sorted queries, interval by interval, in one
    compiled pass: numpy's passes over a gathered per-query table cost several times more.

    cos h comes from sin h as √((1 − s)(1 + s)) (h ≤ β/2 ≤ 90°): as accurate as cos
    except within a few µrad of a 180° dogleg, where the arc itself is undefined. The
    angles are left to numpy's vectorised arctan2, much faster than a scalar one.
    """
    q = 0
    for k in range(counts.size):
        row = table[k]
        for _ in range(counts[k]):
            s = np.sin((md[q] - row[0]) * row[1])
            c = np.sqrt((1.0 - s) * (1.0 + s))
            along = row[2] * s * c
            across = row[2] * s * s
            for axis in range(3):
                pos[q, axis] = row[3 + axis] + along * row[6 + axis] + across * row[9 + axis]
            if angles:
                cos_phi = 1.0 - 2.0 * s * s
                sin_phi = 2.0 * s * c
                for axis in range(3):
                    tangent[axis, q] = cos_phi * row[6 + axis] + sin_phi * row[9 + axis]
            q += 1


def at_tvd(arcs: Arcs, tvd_m: float) -> NDArray:
    """Every MD where the well reaches ``tvd_m`` (same depth frame as ``arcs.pos``), sorted.

    A well crossing the depth several times gives several MDs; one touching it at a
    turning point gives one (two crossings closer than about a millimetre around a
    turning point count as one touch). An interval lying flat at exactly that depth
    gives its upper end.
    """
    md0, half_kappa, tvd0, tv, uv = arcs.table[:, [0, 1, 5, 8, 11]].T
    length = np.diff(arcs.md)
    d = half_kappa * (tvd_m - tvd0)
    a, b = uv - d, tv
    disc = b * b + 4.0 * a * d
    disc = np.where(np.abs(disc) <= TOUCH, 0.0, disc)
    root = np.sqrt(np.where(disc >= 0, disc, np.nan))
    q = -0.5 * (b + np.copysign(root, b))
    with np.errstate(divide="ignore", invalid="ignore"):
        taus = np.stack([q / a, -d / q])
    x = np.arctan(taus) / half_kappa
    tol = 1e-9 * (1.0 + length)
    ok = np.isfinite(x) & (x >= -tol) & (x <= length + tol)
    flat = (a == 0) & (b == 0) & (d == 0)
    found = np.concatenate([(md0 + np.clip(x, 0.0, length))[ok], md0[flat]])
    found = np.unique(found)
    if found.size > 1:
        keep = np.diff(found, prepend=-np.inf) > 1e-9 * (1.0 + np.abs(found))
        found = found[keep]
    return found
