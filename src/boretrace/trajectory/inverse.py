"""The inverse of minimum curvature: station positions → MD, inclination, azimuth.

On a minimum-curvature interval the chord c from one station to the next bisects
the two unit tangents, so the lower tangent is the upper one turned by 180° about
the chord direction ĉ:

    t_{k+1} = 2 (ĉ_k · t_k) ĉ_k − t_k,

and the arc length (the MD step) is |c| · α / sin α, α = angle(t_k, ĉ_k) = β/2.
Given the first tangent, every tangent follows. The turns compose as unit
quaternions (0, ĉ_k); their running product is taken as a parallel prefix scan
(log₂ n vectorised steps) rather than a station-by-station loop.

Without a given first tangent, the first one is taken from the circle through the
first three positions: exact when the first two intervals lie on one arc (a straight
or constant-curvature start), an estimate otherwise. Noise in the positions makes the
tangent walk: the method reconstructs arc chains, it does not smooth.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .mincurve import unit_tangent


class CoincidentPositions(ValueError):
    """Two consecutive positions are the same point; ``index`` is the second one's."""

    def __init__(self, index: int) -> None:
        super().__init__(f"position {index} coincides with the one before it")
        self.index = index


def _quaternion_product(a: NDArray, b: NDArray) -> NDArray:
    """Hamilton products a ⊗ b of quaternions (..., 4) stored as (w, x, y, z)."""
    aw, av = a[..., :1], a[..., 1:]
    bw, bv = b[..., :1], b[..., 1:]
    w = aw * bw - np.sum(av * bv, axis=-1, keepdims=True)
    v = aw * bv + bw * av + np.cross(av, bv)
    return np.concatenate([w, v], axis=-1)


def _running_product(q: NDArray) -> NDArray:
    """Inclusive running products q_k ⊗ … ⊗ q_0 (later turns on the left), (n, 4)."""
    out = q.copy()
    shift = 1
    while shift < len(out):
        out[shift:] = _quaternion_product(out[shift:], out[:-shift])
        shift *= 2
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def _rotate(q: NDArray, v: NDArray) -> NDArray:
    """Vector v (3,) turned by each unit quaternion of q (n, 4)."""
    w, r = q[:, :1], q[:, 1:]
    rv = np.cross(r, v)
    return v + 2.0 * w * rv + 2.0 * np.cross(r, rv)


def first_tangent(pos: NDArray) -> NDArray:
    """Unit tangent at the first position of the circle through the first three.

    Inversion about P0 maps that circle to the line through the images of P1 and P2,
    so the tangent is parallel to (P1 − P0)/|P1 − P0|² − (P2 − P0)/|P2 − P0|².
    With two positions, the chord.
    """
    d1 = pos[1] - pos[0]
    if len(pos) < 3:
        return d1 / np.linalg.norm(d1)
    d2 = pos[2] - pos[0]
    t = d1 / np.dot(d1, d1) - d2 / np.dot(d2, d2)
    norm = np.linalg.norm(t)
    if norm == 0.0:
        return d1 / np.linalg.norm(d1)
    t /= norm
    return t if np.dot(t, d1) > 0 else -t


def survey_from_positions(
    pos_ned_m: ArrayLike,
    first_inc_deg: float | None = None,
    first_azi_deg: float | None = None,
    md0_m: float = 0.0,
) -> tuple[NDArray, NDArray, NDArray]:
    """MD, inclination and azimuth (deg) of the minimum-curvature survey through positions.

    ``pos_ned_m`` (n, 3): north, east, TVD of the stations in order. The first
    tangent is (``first_inc_deg``, ``first_azi_deg``) when both are given, else
    :func:`first_tangent`. MD starts at ``md0_m``. Coincident consecutive positions
    raise :class:`CoincidentPositions`.
    """
    pos = np.asarray(pos_ned_m, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 3 or len(pos) < 2:
        raise ValueError("positions must be an (n, 3) array with n >= 2")
    chord = np.diff(pos, axis=0)
    length = np.linalg.norm(chord, axis=1)
    if np.any(length == 0):
        raise CoincidentPositions(int(np.flatnonzero(length == 0)[0]) + 1)
    direction = chord / length[:, None]
    if first_inc_deg is None or first_azi_deg is None:
        t0 = first_tangent(pos)
    else:
        t0 = unit_tangent(first_inc_deg, first_azi_deg)
    turns = np.concatenate([np.zeros((len(direction), 1)), direction], axis=1)
    tangent = np.vstack([t0, _rotate(_running_product(turns), t0)])
    upper = tangent[:-1]
    half = np.arctan2(
        np.linalg.norm(np.cross(upper, direction), axis=1), np.sum(upper * direction, axis=1)
    )
    md = md0_m + np.concatenate([[0.0], np.cumsum(length / np.sinc(half / np.pi))])
    inc = np.degrees(np.arctan2(np.hypot(tangent[:, 0], tangent[:, 1]), tangent[:, 2]))
    azi = np.mod(np.degrees(np.arctan2(tangent[:, 1], tangent[:, 0])), 360.0)
    return md, inc, azi
