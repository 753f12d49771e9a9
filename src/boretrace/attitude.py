"""Probe attitude: the rotation between NED and the body frame, and survey angles.

A rotation matrix ``R`` here maps NED vectors into body axes, ``v_body = R @ v_ned``;
its rows are the body axes X, Y, Z expressed in NED. Angles follow ISCWSA
(SPE 67616) as fixed in ``docs/conventions.md``: body Z down-hole, gravity
toolface 0 puts body Y on the high side and grows clockwise looking down-hole.
All functions are vectorised over leading axes; angles are in degrees.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def body_from_angles(inc_deg: ArrayLike, azi_deg: ArrayLike, tf_deg: ArrayLike) -> NDArray:
    """Rotation NED → body for inclination, azimuth and gravity toolface, shape (..., 3, 3)."""
    inc, azi, tf = (np.radians(np.asarray(a, dtype=float)) for a in (inc_deg, azi_deg, tf_deg))
    inc, azi, tf = np.broadcast_arrays(inc, azi, tf)
    si, ci, sa, ca, st, ct = (
        np.sin(inc),
        np.cos(inc),
        np.sin(azi),
        np.cos(azi),
        np.sin(tf),
        np.cos(tf),
    )
    zero = np.zeros_like(inc)
    axis = np.stack([si * ca, si * sa, ci], axis=-1)  # probe axis, down-hole
    high = np.stack([ci * ca, ci * sa, -si], axis=-1)  # high side of the hole
    right = np.stack([-sa, ca, zero], axis=-1)  # right side looking down-hole
    x = st[..., None] * high - ct[..., None] * right
    y = ct[..., None] * high + st[..., None] * right
    return np.stack([x, y, axis], axis=-2)


def angles_from_body(rot: ArrayLike) -> dict[str, NDArray]:
    """Inclination, azimuth (0–360), gravity toolface and gyro toolface (0–360) from ``R``.

    Gyro toolface is the north-referenced angle of body Y projected on the
    horizontal: the toolface to use when the hole is too near vertical for a
    gravity toolface or an azimuth.
    """
    r = np.asarray(rot, dtype=float)
    inc = np.degrees(np.arctan2(np.hypot(r[..., 2, 0], r[..., 2, 1]), r[..., 2, 2]))
    azi = np.degrees(np.arctan2(r[..., 2, 1], r[..., 2, 0])) % 360.0
    gtf = np.degrees(np.arctan2(-r[..., 0, 2], -r[..., 1, 2])) % 360.0
    gyro_tf = np.degrees(np.arctan2(r[..., 1, 1], r[..., 1, 0])) % 360.0
    return {"inc_deg": inc, "azi_deg": azi, "gtf_deg": gtf, "gyro_tf_deg": gyro_tf}


def gyrocompass(specific_force: ArrayLike, angular_rate: ArrayLike) -> NDArray:
    """Static gyrocompass: ``R`` (NED → body) from body specific force and earth rate.

    Down is −f/|f|; east is down × ω (the horizontal earth rate points north,
    so only its east-west noise turns the solution); north completes the triad.
    """
    f = np.asarray(specific_force, dtype=float)
    w = np.asarray(angular_rate, dtype=float)
    down = -f / np.linalg.norm(f, axis=-1, keepdims=True)
    east = np.cross(down, w)
    east /= np.linalg.norm(east, axis=-1, keepdims=True)
    north = np.cross(east, down)
    return np.stack([north, east, down], axis=-1)


def wrap180(angle_deg: ArrayLike) -> NDArray:
    """Wrap an angle or angle difference into [−180, 180)."""
    return (np.asarray(angle_deg, dtype=float) + 180.0) % 360.0 - 180.0


def closure(specific_force: ArrayLike, angular_rate: ArrayLike) -> dict[str, NDArray]:
    """Magnitudes a static reading must reproduce: |f|, and ω split into up and horizontal.

    ``earth_rate_v_deg_h`` is ω·(f/|f|), the up component (ωe·sin L at rest);
    ``earth_rate_h_deg_h`` the horizontal magnitude (ωe·cos L at rest).
    """
    f = np.asarray(specific_force, dtype=float)
    w = np.asarray(angular_rate, dtype=float)
    g_total = np.linalg.norm(f, axis=-1)
    vertical = np.sum(w * f, axis=-1) / g_total
    horizontal = np.sqrt(np.maximum(np.sum(w * w, axis=-1) - vertical**2, 0.0))
    return {
        "g_total_ms2": g_total,
        "earth_rate_v_deg_h": vertical,
        "earth_rate_h_deg_h": horizontal,
        "earth_rate_total_deg_h": np.linalg.norm(w, axis=-1),
    }
