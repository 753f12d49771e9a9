"""The five survey calculation methods, each as the position step of every interval.

Every method turns the survey (MD, inclination, azimuth at stations) into the NED
displacement of each interval between two stations; :func:`positions` adds them up
from the tie-on. Minimum curvature (the default) assumes a circular arc between
stations and is the industry standard; the others are kept for comparison with old
listings and their known errors are written down in ``docs/trajectory.md``.

Azimuth differences are always taken the short way round (−180°, 180°], so a well
turning through north is not averaged to south.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .mincurve import minimum_curvature_steps, unit_tangent

DEFAULT_METHOD = "minimum-curvature"


def wrap_180(angle_deg: ArrayLike) -> NDArray:
    """Angle folded into (−180°, 180°], degrees."""
    return 180.0 - np.mod(180.0 - np.asarray(angle_deg, dtype=float), 360.0)


def _direction(inc_rad: NDArray, azi_rad: NDArray) -> NDArray:
    s = np.sin(inc_rad)
    return np.stack([s * np.cos(azi_rad), s * np.sin(azi_rad), np.cos(inc_rad)], axis=-1)


def _minimum_curvature(md: NDArray, inc_deg: NDArray, azi_deg: NDArray) -> NDArray:
    """Minimum curvature: ΔP = ΔMD/2 · RF(β) · (t1 + t2), RF = tan(β/2)/(β/2)."""
    return minimum_curvature_steps(md, inc_deg, azi_deg)[0]


def balanced_tangential_steps(md: NDArray, inc_deg: NDArray, azi_deg: NDArray) -> NDArray:
    """Balanced tangential: ΔP = ΔMD/2 · (t1 + t2), minimum curvature without RF."""
    t = unit_tangent(inc_deg, azi_deg)
    return (0.5 * np.diff(md))[:, None] * (t[:-1] + t[1:])


def tangential_steps(md: NDArray, inc_deg: NDArray, azi_deg: NDArray) -> NDArray:
    """Tangential: ΔP = ΔMD · t2, the direction at the lower (deeper) station."""
    return np.diff(md)[:, None] * unit_tangent(inc_deg[1:], azi_deg[1:])


def _mean_angles(inc_deg: NDArray, azi_deg: NDArray) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Mean inclination and azimuth of each interval and half their changes, rad."""
    inc = np.radians(inc_deg)
    half_inc = 0.5 * np.diff(inc)
    half_azi = 0.5 * np.radians(wrap_180(np.diff(azi_deg)))
    return inc[:-1] + half_inc, np.radians(azi_deg[:-1]) + half_azi, half_inc, half_azi


def average_angle_steps(md: NDArray, inc_deg: NDArray, azi_deg: NDArray) -> NDArray:
    """Average angle: ΔP = ΔMD · t(Ī, Ā), the direction of the mean angles."""
    inc_m, azi_m, _, _ = _mean_angles(inc_deg, azi_deg)
    return np.diff(md)[:, None] * _direction(inc_m, azi_m)


def radius_of_curvature_steps(md: NDArray, inc_deg: NDArray, azi_deg: NDArray) -> NDArray:
    """Radius of curvature: inclination linear in MD, azimuth linear in horizontal length.

    The classic formulas, e.g. ΔTVD = ΔMD (sin I2 − sin I1)/(I2 − I1), are rewritten
    with sum-to-product identities as the average-angle direction scaled by
    sinc(ΔI/2) (and sinc(ΔA/2) horizontally), which is exact and has no 0/0 when
    the inclination or azimuth does not change.
    """
    inc_m, azi_m, half_inc, half_azi = _mean_angles(inc_deg, azi_deg)
    si = np.sinc(half_inc / np.pi)
    sa = np.sinc(half_azi / np.pi)
    horizontal = np.sin(inc_m) * si * sa
    step = np.stack(
        [horizontal * np.cos(azi_m), horizontal * np.sin(azi_m), np.cos(inc_m) * si], axis=-1
    )
    return np.diff(md)[:, None] * step


METHODS: dict[str, Callable[[NDArray, NDArray, NDArray], NDArray]] = {
    "minimum-curvature": _minimum_curvature,
    "radius-of-curvature": radius_of_curvature_steps,
    "balanced-tangential": balanced_tangential_steps,
    "average-angle": average_angle_steps,
    "tangential": tangential_steps,
}
"""Method name (as on the command line) → function giving the (n − 1, 3) NED steps."""


def positions(
    md_m: ArrayLike,
    inc_deg: ArrayLike,
    azi_deg: ArrayLike,
    method: str = DEFAULT_METHOD,
    tie_ned_m: ArrayLike = (0.0, 0.0, 0.0),
) -> NDArray:
    """Station positions (n, 3) as north, east, TVD in metres; the first sits at the tie-on.

    ``method`` is one of :data:`METHODS`; an unknown name raises ``KeyError``.
    """
    md, inc, azi = (np.asarray(a, dtype=float) for a in (md_m, inc_deg, azi_deg))
    steps = METHODS[method](md, inc, azi)
    pos = np.empty((len(md), 3))
    pos[0] = tie_ned_m
    np.cumsum(steps, axis=0, out=pos[1:])
    pos[1:] += pos[0]
    return pos
