"""From the counter's depth to the sensor's: stretch, thermal expansion, measure point, and
the depth closure at surface.

For every sample of the depth log (counter reading D, m; surface tension T_s, N):

    stretch   s = D · (T_s + W) / (2·EA)       a tension falling linearly from T_s at the
                                               surface to the tool's weight in fluid W
    thermal   e = α · ∫₀ᴰ (T(x) − T_ref) dx    T(x) the temperature log (PT100 against MD),
                                               T_ref the cable's temperature at the wheel
    sensor    MD = D + s + e − offset          offset: the sensor above the tool's zero point

Without a tension column the surface tension is taken as W + w·D (the cable's weight in
fluid, a vertical hole; a note says so). The temperature log is linear between its
readings, extended to the surface along the line through its two shallowest readings
and held beyond the deepest. The closure compares the counter's first and last samples
(the tool at the surface before and after the run) against ``closure_limit_per_1000``
of the deepest reading (1 per 1000: 1 ft per 1000 ft).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .cable import Cable
from .depth import DepthLog

SURFACE_FRACTION = 0.02
"""The log starts and ends at the surface when its first and last readings are within
2 % of its deepest: otherwise the closure is not checked."""
GRID_M = 5.0


@dataclass(frozen=True)
class TemperatureLog:
    """Temperature against MD (sorted), and where it came from."""

    md_m: NDArray
    temp_c: NDArray
    source: str

    def at(self, md_m: NDArray) -> NDArray:
        """Temperature at each MD: linear between readings, extended to the surface along
        the two shallowest readings, held beyond the deepest."""
        md, t = self.md_m, self.temp_c
        inside = np.interp(md_m, md, t)
        if len(md) > 1 and md[1] > md[0]:
            slope = (t[1] - t[0]) / (md[1] - md[0])
            inside = np.where(md_m < md[0], t[0] + slope * (md_m - md[0]), inside)
        return inside

    @property
    def surface_c(self) -> float:
        """The temperature the log gives at MD 0."""
        return float(self.at(np.array([0.0]))[0])


def temperature_log(md_m: NDArray, temp_c: NDArray, source: str) -> TemperatureLog | None:
    """The temperature log from readings at MDs (NaN and duplicates dropped); None when
    fewer than one reading remains."""
    ok = np.isfinite(md_m) & np.isfinite(temp_c) & (md_m > 0)
    if not ok.any():
        return None
    md, idx = np.unique(np.asarray(md_m)[ok], return_index=True)
    return TemperatureLog(md, np.asarray(temp_c)[ok][idx], source)


@dataclass(frozen=True)
class Closure:
    """The counter's reading at the surface before and after the run."""

    start_m: float
    end_m: float
    deepest_m: float
    limit_per_1000: float

    @property
    def misclosure_m(self) -> float:
        return self.end_m - self.start_m

    @property
    def per_1000(self) -> float:
        return 1000.0 * abs(self.misclosure_m) / self.deepest_m if self.deepest_m > 0 else 0.0

    @property
    def status(self) -> str:
        """``pass``, ``fail``, or ``not checked`` when the log does not start and end at
        the surface."""
        near = SURFACE_FRACTION * self.deepest_m
        if self.deepest_m <= 0 or abs(self.start_m) > near or abs(self.end_m) > near:
            return "not checked"
        return "pass" if self.per_1000 <= self.limit_per_1000 else "fail"

    def describe(self) -> str:
        if self.status == "not checked":
            return (
                f"depth closure not checked: the log starts at {self.start_m:.2f} m and ends at "
                f"{self.end_m:.2f} m, not at the surface"
            )
        return (
            f"depth closure {self.status}: counter {self.start_m:.2f} m before the run, "
            f"{self.end_m:.2f} m after ({self.misclosure_m:+.2f} m over {self.deepest_m:.0f} m, "
            f"{self.per_1000:.2f} per 1000, limit {self.limit_per_1000:g})"
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "status": self.status,
            "start_m": self.start_m,
            "end_m": self.end_m,
            "misclosure_m": self.misclosure_m,
            "deepest_m": self.deepest_m,
            "per_1000": self.per_1000,
            "limit_per_1000": self.limit_per_1000,
            "text": self.describe(),
        }


@dataclass(frozen=True)
class DepthCorrection:
    """The corrected log and each correction per log sample (m), with what went in."""

    cable: Cable
    corrected: DepthLog
    stretch_m: NDArray
    thermal_m: NDArray
    reference_temp_c: float | None
    temperature_source: str
    closure: Closure
    notes: tuple[str, ...]

    def summary(self) -> dict[str, Any]:
        """run.json's ``depth`` block: the cable used and the corrections at the deepest."""
        deepest = int(np.argmax(self.corrected.depth_m))
        return {
            "cable": self.cable.to_dict(),
            "reference_temp_c": self.reference_temp_c,
            "temperature_log": self.temperature_source,
            "at_deepest": {
                "counter_m": float(self.corrected.depth_m[deepest] - self.total_m[deepest]),
                "stretch_m": float(self.stretch_m[deepest]),
                "thermal_m": float(self.thermal_m[deepest]),
                "measure_point_m": -self.cable.measure_point_offset_m,
                "corrected_m": float(self.corrected.depth_m[deepest]),
            },
            "closure": self.closure.to_dict(),
            "notes": list(self.notes),
        }

    @property
    def total_m(self) -> NDArray:
        """The whole correction per sample: sensor MD minus counter reading."""
        return self.stretch_m + self.thermal_m - self.cable.measure_point_offset_m


def stretch_m(depth_m: NDArray, tension_n: NDArray, cable: Cable) -> NDArray:
    """Elastic stretch of the cable in the hole, m (linear tension profile)."""
    length = np.maximum(depth_m, 0.0)
    return length * (tension_n + cable.tool_weight_in_fluid_n) / (2.0 * cable.axial_stiffness_n)


def thermal_m(
    depth_m: NDArray, temps: TemperatureLog, reference_c: float, alpha_per_k: float
) -> NDArray:
    """Thermal extension of the cable in the hole, m: α ∫₀ᴰ (T(x) − T_ref) dx."""
    length = np.maximum(depth_m, 0.0)
    top = float(length.max()) if length.size else 0.0
    grid = np.linspace(0.0, top, max(int(np.ceil(top / GRID_M)) + 1, 2))
    excess = temps.at(grid) - reference_c
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (excess[1:] + excess[:-1]) * np.diff(grid))])
    return alpha_per_k * np.interp(length, grid, cum)


def correct_log(log: DepthLog, cable: Cable, temps: TemperatureLog | None) -> DepthCorrection:
    """The depth log with every sample corrected to the sensor's MD (module docstring)."""
    notes = []
    depth = log.depth_m
    if log.tension_kn is not None:
        tension = np.maximum(log.tension_kn, 0.0) * 1000.0
    else:
        tension = cable.tool_weight_in_fluid_n + cable.weight_in_fluid_n_per_m * np.maximum(
            depth, 0.0
        )
        notes.append(
            "the depth log has no tension: the stretch takes the tool's and the cable's weight "
            "in fluid in a vertical hole"
        )
    s = stretch_m(depth, tension, cable)
    if temps is None:
        e = np.zeros_like(depth)
        reference = cable.reference_temp_c
        notes.append("no temperature log (no PT100 readings at depth): no thermal correction")
        source = "none"
    else:
        reference = temps.surface_c if cable.reference_temp_c is None else cable.reference_temp_c
        e = thermal_m(depth, temps, reference, cable.thermal_expansion_per_k)
        source = temps.source
    corrected = replace(log, depth_m=depth + s + e - cable.measure_point_offset_m)
    closure = Closure(
        float(depth[0]), float(depth[-1]), float(depth.max()), cable.closure_limit_per_1000
    )
    return DepthCorrection(cable, corrected, s, e, reference, source, closure, tuple(notes))
