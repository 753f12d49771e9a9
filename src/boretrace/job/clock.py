"""The tool clock against true time: offset and drift from the job's clock checks.

A clock check reads the PC's time (taken as true, UTC) and the tool's time together, at
set-up and again after the run. The tool's clock is modelled as linear in true time,
so true = α + β·tool with β = 1 − drift: two checks give both exactly, more are fitted
by least squares, one gives the offset only (β = 1) and none leaves the tool's times as
they are. A drift above :data:`MAX_DRIFT_PPM` is refused: no real-time clock drifts
that much, so the checks themselves must be wrong.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError
from .folder import ClockCheck

MAX_DRIFT_PPM = 1000.0
"""Largest believable clock drift, parts per million (86 s per day)."""


@dataclass(frozen=True)
class ClockModel:
    """true = ``offset_s`` + ``rate`` · (tool − ``tool_ref_s``) + ``tool_ref_s`` (s since 1970)."""

    checks: int
    tool_ref_s: float
    offset_s: float  # true − tool at tool_ref_s
    rate: float  # d(true)/d(tool)

    def to_true(self, tool_s: ArrayLike) -> NDArray:
        """Tool-clock times → corrected (true) times, s since 1970 UTC."""
        tool = np.asarray(tool_s, dtype=float)
        return tool + self.offset_s + (self.rate - 1.0) * (tool - self.tool_ref_s)

    @property
    def drift_ppm(self) -> float:
        """How fast the tool's clock gains on true time, ppm (positive: it runs fast)."""
        return (1.0 / self.rate - 1.0) * 1e6

    def describe(self) -> str:
        """The correction in words, for the report and the run's record."""
        if self.checks == 0:
            return "no clock checks: the tool's times are used as they are (not verified)"
        ahead = -self.offset_s
        where = f"{abs(ahead):.3f} s {'ahead of' if ahead >= 0 else 'behind'} true time"
        if self.checks == 1:
            return f"one clock check: the tool's clock was {where}; offset corrected, drift unknown"
        return (
            f"{self.checks} clock checks: the tool's clock was {where} at the first check and "
            f"drifted {self.drift_ppm:+.2f} ppm; offset and drift corrected"
        )


def fit_clock(checks: Sequence[ClockCheck], source: str = "job.json") -> ClockModel:
    """The tool-to-true clock model from the clock checks (see the module docstring)."""
    if not checks:
        return ClockModel(0, 0.0, 0.0, 1.0)
    tool = np.array([c.tool_time.timestamp() for c in checks])
    true = np.array([c.pc_time.timestamp() for c in checks])
    ref = float(tool[0])
    if len(checks) == 1:
        return ClockModel(1, ref, float(true[0] - tool[0]), 1.0)
    x = tool - ref
    if np.ptp(x) <= 0:
        raise InputError(
            "clock checks at the same tool time cannot give a drift", source, field="clock_checks"
        )
    rate, intercept = np.polyfit(x, true - ref, 1)
    model = ClockModel(len(checks), ref, float(intercept), float(rate))
    if abs(model.drift_ppm) > MAX_DRIFT_PPM:
        raise InputError(
            f"the clock checks imply a drift of {model.drift_ppm:.0f} ppm (at most "
            f"{MAX_DRIFT_PPM:g} is believable): check their times",
            source,
            field="clock_checks",
        )
    return model
