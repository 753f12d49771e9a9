"""A virtual well: its true survey, its site and its geothermal temperature.

The well is a plausible directional profile — near-vertical (a slight drift) down to a
kick-off, a build at constant rate to the hold inclination, a hold with an optional
turn, an optional drop before TD — sampled every 10 m as the **true survey** that the
virtual probe follows. ``well.csv`` (``md_m,inc_deg,azi_deg``) is a survey table that
``trajectory.survey.read_survey_csv`` reads; ``well.json`` holds the site and the
temperature model T(TVD) = surface_temp_c + gradient_c_per_km · TVD / 1000.

Between the listed stations the probe follows the minimum-curvature arcs
(``trajectory.interpolate``), so position and direction are exact at any MD.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..calfile import read_json
from ..earth import Site
from ..errors import InputError
from ..fileio import write_json
from ..inputs import MAX_MD_M, json_number
from ..tables import write_table
from ..trajectory.interpolate import Arcs, arcs, at_md
from ..trajectory.survey import read_survey_csv

WELL_FORMAT = "boretrace-sim-well"
STEP_M = 10.0
"""Spacing of the true survey, m."""

META_KEYS = (
    "name",
    "latitude_deg",
    "longitude_deg",
    "height_m",
    "surface_temp_c",
    "gradient_c_per_km",
    "td_m",
)
META_BOUNDS = {
    "latitude_deg": (-90.0, 90.0),
    "longitude_deg": (-180.0, 360.0),
    "height_m": (-12000.0, 12000.0),
    "surface_temp_c": (-100.0, 400.0),
    "gradient_c_per_km": (-200.0, 500.0),
    "td_m": (0.0, MAX_MD_M),
}
DERIVED_KEYS = ("tvd_td_m", "bottom_hole_temp_c", "units")
"""Keys of ``well.json`` computed from the rest (written for people, not read back)."""


@dataclass(frozen=True)
class Profile:
    """Shape of a directional well. Rates are in deg per 30 m, depths in m MD.

    kickoff_m       end of the near-vertical section
    drift_inc_deg   inclination reached at the kick-off (drift of the "vertical" hole); it
                    grows from a fifth of this at the surface, so that the azimuth is
                    defined everywhere
    build_deg_30m   build rate from the kick-off to ``hold_inc_deg``
    azimuth_deg     direction of the well down to the turn
    turn_deg_30m    turn rate (positive clockwise) over ``turn_length_m`` from
                    ``turn_start_m``; 0 for none
    drop_deg_30m    drop rate over the last ``drop_length_m`` before TD; 0 for none
    """

    td_m: float = 3000.0
    kickoff_m: float = 600.0
    drift_inc_deg: float = 0.5
    build_deg_30m: float = 2.5
    hold_inc_deg: float = 40.0
    azimuth_deg: float = 120.0
    turn_deg_30m: float = 0.0
    turn_start_m: float = 0.0
    turn_length_m: float = 0.0
    drop_deg_30m: float = 0.0
    drop_length_m: float = 0.0

    @classmethod
    def random(cls, rng: np.random.Generator, td_m: float = 3000.0) -> Profile:
        """A random geothermal-style profile: kick-off at 15–25 % of TD, build 2–3°/30 m
        to 30–50°, a turn of ±0.3–0.8°/30 m over part of the hold, a drop half the time."""
        kickoff = float(rng.uniform(0.15, 0.25) * td_m)
        build = float(rng.uniform(2.0, 3.0))
        hold = float(rng.uniform(30.0, 50.0))
        end_build = kickoff + (hold - 0.5) / build * 30.0
        turn_start = float(end_build + rng.uniform(0.05, 0.2) * td_m)
        drop = rng.random() < 0.5
        return cls(
            td_m=float(td_m),
            kickoff_m=kickoff,
            drift_inc_deg=float(rng.uniform(0.2, 1.0)),
            build_deg_30m=build,
            hold_inc_deg=hold,
            azimuth_deg=float(rng.uniform(0.0, 360.0)),
            turn_deg_30m=float(rng.choice([-1.0, 1.0]) * rng.uniform(0.3, 0.8)),
            turn_start_m=turn_start,
            turn_length_m=float(rng.uniform(0.1, 0.25) * td_m),
            drop_deg_30m=float(rng.uniform(0.5, 1.0)) if drop else 0.0,
            drop_length_m=float(rng.uniform(0.05, 0.1) * td_m) if drop else 0.0,
        )

    def angles(self, md_m: ArrayLike) -> tuple[NDArray, NDArray]:
        """Inclination and azimuth (deg) at each MD: the profile in closed form."""
        md = np.asarray(md_m, dtype=float)
        build = self.drift_inc_deg + self.build_deg_30m / 30.0 * (md - self.kickoff_m)
        inc = np.where(
            md < self.kickoff_m,
            self.drift_inc_deg * (0.2 + 0.8 * md / self.kickoff_m),
            np.minimum(build, self.hold_inc_deg),
        )
        drop_from = self.td_m - self.drop_length_m
        inc = inc - self.drop_deg_30m / 30.0 * np.clip(md - drop_from, 0.0, None)
        turned = np.clip(md - self.turn_start_m, 0.0, self.turn_length_m)
        azi = (self.azimuth_deg + self.turn_deg_30m / 30.0 * turned) % 360.0
        return inc, azi


@dataclass(frozen=True)
class Well:
    """The true survey (MD order) and the ``well.json`` metadata."""

    md_m: NDArray
    inc_deg: NDArray
    azi_deg: NDArray
    name: str
    latitude_deg: float
    longitude_deg: float
    height_m: float
    surface_temp_c: float
    gradient_c_per_km: float
    extra: dict = field(default_factory=dict)

    @property
    def td_m(self) -> float:
        """Total depth, m MD."""
        return float(self.md_m[-1])

    @cached_property
    def arcs(self) -> Arcs:
        """Minimum-curvature arcs of the true survey, from the wellhead at (0, 0, 0)."""
        return arcs(self.md_m, self.inc_deg, self.azi_deg)

    @property
    def site(self) -> Site:
        """The wellhead: latitude, height and WGS84 normal gravity."""
        return Site(self.latitude_deg, self.height_m)

    def meta(self) -> dict:
        """The content of ``well.json``."""
        tvd_td = float(self.arcs.pos[-1, 2])
        return {
            "format": WELL_FORMAT,
            "version": 1,
            "name": self.name,
            "latitude_deg": self.latitude_deg,
            "longitude_deg": self.longitude_deg,
            "height_m": self.height_m,
            "surface_temp_c": self.surface_temp_c,
            "gradient_c_per_km": self.gradient_c_per_km,
            "td_m": self.td_m,
            "tvd_td_m": tvd_td,
            "bottom_hole_temp_c": float(temperature_at(self, self.td_m)),
            "units": {
                "md_m": "m",
                "angles": "deg, azimuth from true north",
                "gradient_c_per_km": "degC per km of TVD",
            },
            **self.extra,
        }


def make_well(
    profile: Profile,
    name: str = "GT-1",
    latitude_deg: float = 34.0,
    longitude_deg: float = 108.9,
    height_m: float = 450.0,
    surface_temp_c: float = 15.0,
    bottom_hole_temp_c: float = 250.0,
) -> Well:
    """The well of ``profile`` every 10 m (TD included), with the gradient set so that the
    temperature at TD is ``bottom_hole_temp_c``."""
    md = np.append(np.arange(0.0, profile.td_m, STEP_M), profile.td_m)
    inc, azi = profile.angles(md)
    well = Well(md, inc, azi, name, latitude_deg, longitude_deg, height_m, surface_temp_c, 0.0)
    tvd_td = float(well.arcs.pos[-1, 2])
    gradient = (bottom_hole_temp_c - surface_temp_c) / tvd_td * 1000.0
    return Well(
        md,
        inc,
        azi,
        name,
        latitude_deg,
        longitude_deg,
        height_m,
        surface_temp_c,
        gradient,
        {"profile": asdict(profile)},
    )


def well_at(well: Well, md_m: ArrayLike) -> tuple[NDArray, NDArray, NDArray]:
    """Position (n, 3) NED from the wellhead, inclination and azimuth (deg) at each MD
    (clipped to the surveyed range: above the top the probe is at the top)."""
    md = np.clip(np.asarray(md_m, dtype=float), well.md_m[0], well.md_m[-1])
    pos, inc, azi = at_md(well.arcs, md.ravel())
    azi = np.mod(azi, 360.0) + 0.0  # no -0.0
    return pos.reshape((*md.shape, 3)), inc.reshape(md.shape), azi.reshape(md.shape)


def temperature_at(well: Well, md_m: ArrayLike) -> NDArray:
    """Borehole (formation) temperature at each MD, °C, from the gradient at its TVD."""
    tvd = well_at(well, md_m)[0][..., 2]
    return well.surface_temp_c + well.gradient_c_per_km * tvd / 1000.0


def write_well(out_dir: Path, well: Well) -> tuple[Path, Path]:
    """``well.csv`` (the true survey) and ``well.json``; returns their paths."""
    csv_path, json_path = out_dir / "well.csv", out_dir / "well.json"
    write_table(
        csv_path,
        {"md_m": well.md_m, "inc_deg": well.inc_deg, "azi_deg": well.azi_deg},
        {"md_m": ".2f", "inc_deg": ".6f", "azi_deg": ".6f"},
    )
    write_json(json_path, well.meta())
    return csv_path, json_path


def read_well(csv_path: Path, json_path: Path) -> Well:
    """Read ``well.csv`` and ``well.json``; bad or missing values raise InputError."""
    survey = read_survey_csv(csv_path)
    doc = read_json(json_path)
    values = {}
    for key in META_KEYS[1:]:
        lo, hi = META_BOUNDS[key]
        values[key] = json_number(doc, key, json_path, lo=lo, hi=hi)
    try:
        Site(values["latitude_deg"], values["height_m"])
    except ValueError as exc:
        raise InputError(str(exc), json_path, field="latitude_deg") from None
    if abs(values["td_m"] - survey.md_m[-1]) > 0.01:
        raise InputError(
            f"td_m {values['td_m']:g} differs from the survey's last MD {survey.md_m[-1]:g}",
            json_path,
            field="td_m",
        )
    skip = (*META_KEYS, *DERIVED_KEYS, "format", "version")
    extra = {k: v for k, v in doc.items() if k not in skip}
    return Well(
        survey.md_m,
        survey.inc_deg,
        survey.azi_deg,
        str(doc.get("name", "")),
        values["latitude_deg"],
        values["longitude_deg"],
        values["height_m"],
        values["surface_temp_c"],
        values["gradient_c_per_km"],
        extra,
    )
