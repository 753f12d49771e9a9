"""Chamber-step design for the calibration over temperature, and its schedule.

The default design puts the N steps at the Chebyshev–Lobatto points of the range,
T_k = centre − half·cos(π k / (N − 1)): both ends are measured (so the survey never
extrapolates inside the calibrated range), the points crowd toward the ends where a
polynomial fit is least certain, interpolation through them is near-minimax for any
order below N, and for N = p + 1 they are close to the D-optimal design of a degree-p
polynomial (the Legendre–Lobatto points). The uniform design (equal spacing, the
"uniform design" of the literature in one factor) is offered for comparison; the
D-efficiency of both for a given order is reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

DESIGNS = ("chebyshev", "uniform")


def design_steps(lo_c: float, hi_c: float, n: int, design: str = "chebyshev") -> NDArray:
    """``n`` chamber temperatures over [lo, hi], coldest first."""
    if n < 2:
        raise ValueError("a design needs at least two steps")
    k = np.arange(n)
    x = -np.cos(np.pi * k / (n - 1)) if design == "chebyshev" else np.linspace(-1.0, 1.0, n)
    return lo_c + (hi_c - lo_c) * (x + 1.0) / 2.0


def d_criterion(steps_c: NDArray, order: int, lo_c: float, hi_c: float) -> float:
    """det(M)^(1/(p+1)) of the per-point information matrix of a degree-``order`` fit
    on the range scaled to [−1, 1]: larger is better, comparable between designs."""
    x = 2.0 * (np.asarray(steps_c) - lo_c) / (hi_c - lo_c) - 1.0
    v = x[:, None] ** np.arange(order + 1)
    det = np.linalg.det(v.T @ v / len(x))
    return float(max(det, 0.0) ** (1.0 / (order + 1)))


@dataclass(frozen=True)
class ChamberStep:
    """One step of the chamber programme: when it starts, how long the ramp to it takes."""

    temp_c: float
    start_s: float
    ramp_s: float
    dwell_s: float
    measure_s: float


def schedule(
    steps_c: NDArray,
    dwell_s: float,
    measure_s: float,
    ramp_rate_c_min: float,
    start_c: float,
) -> list[ChamberStep]:
    """The programme from ``start_c`` through ``steps_c`` in order: ramp, soak, measure."""
    out, t, temp = [], 0.0, start_c
    for target in steps_c:
        ramp = abs(float(target) - temp) / ramp_rate_c_min * 60.0
        out.append(ChamberStep(float(target), t, ramp, dwell_s, measure_s))
        t += ramp + dwell_s + measure_s
        temp = float(target)
    return out
