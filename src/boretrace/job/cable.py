"""The wireline and the tool on it, as the job describes them (``job.json`` ``cable``).

The depth counter measures the cable that passes its wheel at the surface; the sensor's
depth differs by the cable's elastic stretch under its tension, its thermal expansion in
the hot hole, and the sensor's measure-point offset above the tool's zero point (the
point put at the depth reference when the counter is zeroed). ``depth_correction``
turns these fields into metres.

Presets name common cables. Their figures are **nominal**, derived from the cable's
size and the textbook properties of carbon steel (E ≈ 200 GPa, ρ ≈ 7850 kg/m³, α ≈
12·10⁻⁶ /K); the armoured cables' load-bearing (armour) area and weight in air are
estimates for the construction, not a maker's datasheet. A job states its own figures
(from the cable's datasheet) by giving the fields; a preset only fills the ones it
leaves out, and the run records which figures it used.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..inputs import json_number

G_M_S2 = 9.80665
WIRELINE_TYPES = ("slickline", "mono-conductor", "multi-conductor", "braided")


@dataclass(frozen=True)
class Cable:
    """A wireline, the tool hanging on it, the well fluid and the depth-closure rule.

    Units are in the names; ``reference_temp_c`` None means the temperature log's
    surface value (the cable is measured at the wheel at that temperature).
    """

    name: str = "mono-3/16"
    wireline_type: str = "mono-conductor"
    diameter_mm: float = 4.70
    metallic_area_mm2: float = 10.0
    modulus_gpa: float = 200.0
    weight_n_per_m: float = 0.87
    thermal_expansion_per_k: float = 12e-6
    tool_mass_kg: float = 80.0
    tool_volume_l: float = 22.0
    fluid_density_kg_m3: float = 1000.0
    measure_point_offset_m: float = 1.2
    reference_temp_c: float | None = None
    closure_limit_per_1000: float = 1.0
    preset: bool = True  # the figures are a preset's nominal ones, not the job's own

    @property
    def axial_stiffness_n(self) -> float:
        """EA, N: the force that would stretch the cable by its own length."""
        return self.modulus_gpa * 1e9 * self.metallic_area_mm2 * 1e-6

    @property
    def tool_weight_in_fluid_n(self) -> float:
        """The tool's weight less the fluid it displaces, N."""
        return (self.tool_mass_kg - self.fluid_density_kg_m3 * self.tool_volume_l / 1000) * G_M_S2

    @property
    def weight_in_fluid_n_per_m(self) -> float:
        """The cable's weight less the fluid its cross-section displaces, N/m."""
        displaced = self.fluid_density_kg_m3 * G_M_S2 * math.pi / 4 * (self.diameter_mm / 1000) ** 2
        return self.weight_n_per_m - displaced

    @property
    def stretch_m_per_km_kn(self) -> float:
        """The stretch coefficient: m of stretch per km of cable per kN of tension."""
        return 1000.0 * 1000.0 / self.axial_stiffness_n

    def to_dict(self) -> dict[str, Any]:
        """The figures used, for run.json and the report."""
        return asdict(self) | {
            "axial_stiffness_mn": self.axial_stiffness_n / 1e6,
            "tool_weight_in_fluid_kn": self.tool_weight_in_fluid_n / 1000,
            "stretch_m_per_km_kn": self.stretch_m_per_km_kn,
        }


PRESETS = {
    "slickline-0.108": Cable("slickline-0.108", "slickline", 2.743, 5.91, 200.0, 0.455, 12e-6),
    "slickline-0.125": Cable("slickline-0.125", "slickline", 3.175, 7.92, 200.0, 0.610, 12e-6),
    "mono-3/16": Cable(),
    "mono-7/32": Cable("mono-7/32", "mono-conductor", 5.66, 14.5, 200.0, 1.25, 12e-6),
    "hepta-15/32": Cable("hepta-15/32", "multi-conductor", 11.8, 62.0, 190.0, 5.5, 12e-6),
}
"""Nominal figures of common cables (see the module docstring for where they come from):
solid steel slickline 0.108" and 0.125" (area = πd²/4, weight = ρ·g·area); armoured
mono-conductor 3/16" (0.185") and 7/32" (0.223"), seven-conductor 15/32" (armour area and
weight estimated for the construction)."""

_LIMITS = {
    "diameter_mm": (0.5, 50.0),
    "metallic_area_mm2": (0.1, 2000.0),
    "modulus_gpa": (1.0, 400.0),
    "weight_n_per_m": (0.0, 200.0),
    "thermal_expansion_per_k": (0.0, 1e-4),
    "tool_mass_kg": (0.1, 5000.0),
    "tool_volume_l": (0.0, 2000.0),
    "fluid_density_kg_m3": (0.0, 3000.0),
    "measure_point_offset_m": (-50.0, 50.0),
    "reference_temp_c": (-60.0, 400.0),
    "closure_limit_per_1000": (0.0, 100.0),
}


def read_cable(block: Any, source: str | Path) -> Cable:
    """The ``cable`` block of job.json: a preset's name, or an object with ``preset`` and
    any fields that replace the preset's; InputError naming ``cable.<key>``."""
    if isinstance(block, str):
        block = {"preset": block}
    if not isinstance(block, dict):
        raise InputError("expected a preset name or an object", source, field="cable")
    name = block.get("preset", "mono-3/16")
    if name not in PRESETS:
        raise InputError(
            f"unknown cable preset {name!r}; presets: {', '.join(PRESETS)}",
            source,
            field="cable.preset",
        )
    unknown = set(block) - set(_LIMITS) - {"preset", "name", "wireline_type"}
    if unknown:
        raise InputError(f"unknown key(s) {', '.join(sorted(unknown))}", source, field="cable")
    cable = PRESETS[name]
    changes: dict[str, Any] = {}
    for key, (lo, hi) in _LIMITS.items():
        if key in block and block[key] is not None:
            changes[key] = json_number(block, key, source, f"cable.{key}", lo, hi)
    kind = block.get("wireline_type", cable.wireline_type)
    if kind not in WIRELINE_TYPES:
        raise InputError(
            f"expected one of {', '.join(WIRELINE_TYPES)}", source, field="cable.wireline_type"
        )
    own = {k for k in changes if k not in ("measure_point_offset_m", "reference_temp_c")}
    label = str(block.get("name") or name)
    cable = replace(cable, **changes, wireline_type=kind, name=label, preset=not own)
    if cable.tool_weight_in_fluid_n <= 0:
        raise InputError(
            "the tool floats: its mass is less than the fluid it displaces",
            source,
            field="cable.tool_mass_kg",
        )
    return cable
