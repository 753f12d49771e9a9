"""The surface winch's depth log: what the depth counter and the load cell record.

The counter measures the cable paid out, not the probe's depth: the cable stretches
under its tension, the counter wheel has a scale error and the zero an offset.

    tension     T = W_tool + w·TVD − sign(v)·μ·(w·H + W_tool·sin I) + noise      (kN)
    stretch     s = c · (MD / 1000) · (T + W_tool) / 2                              (m)
    counter     D = offset + (1 + ε) · (MD − s)                                    (m)

H = ∫ sin I dMD is the along-hole length's horizontal part (the cable lying on the low
side); friction acts against the motion (lowers the tension running in, raises it
running out) and vanishes at a stop. The stretch uses the mean of the surface and
tool-end tensions, i.e. a linear tension profile along the cable; the load cell
records the tension with its noise, the stretch follows the noise-free one. Defaults: a 3/16"
mono-conductor cable, w = 0.8 N/m buoyed, EA ≈ 2 MN (c = 0.5 m per km per kN), an
80 kg probe with its flask (W = 0.8 kN buoyed), μ = 0.2, tension noise 0.02 kN;
random per job: ε ~ N(0, 5e-4) (0.5 m/km), offset ~ U(−0.5, 0.5) m.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from datetime import timedelta

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..tables import format_time
from .run import RunPlan, depth_at
from .well import Well, well_at


@dataclass(frozen=True)
class Winch:
    """Depth-counter errors and the cable's load model (see the module docstring)."""

    scale_error: float = 0.0
    offset_m: float = 0.0
    stretch_m_per_km_kn: float = 0.5
    tool_weight_kn: float = 0.8
    cable_weight_kn_per_km: float = 0.8
    friction: float = 0.2
    tension_noise_kn: float = 0.02
    sample_s: float = 1.0

    @classmethod
    def random(cls, rng: np.random.Generator) -> Winch:
        """A winch with a random counter scale error and zero offset."""
        return cls(scale_error=float(rng.normal(0.0, 5e-4)), offset_m=float(rng.uniform(-0.5, 0.5)))

    def to_dict(self) -> dict[str, float]:
        """The parameters, for ``job_truth.json``."""
        return asdict(self)


def tension_kn(well: Well, winch: Winch, md_m: ArrayLike, velocity_m_s: ArrayLike) -> NDArray:
    """Noise-free surface tension, kN, with the probe at ``md_m`` moving at ``velocity``
    (positive running in)."""
    md = np.asarray(md_m, dtype=float)
    pos, inc, _ = well_at(well, md)
    sin_inc = np.sin(np.radians(well.inc_deg))
    lying = np.concatenate(
        [[0.0], np.cumsum(0.5 * (sin_inc[1:] + sin_inc[:-1]) * np.diff(well.md_m))]
    )
    horizontal_km = np.interp(md, well.md_m, lying) / 1000.0
    w, tool = winch.cable_weight_kn_per_km, winch.tool_weight_kn
    drag = winch.friction * (w * horizontal_km + tool * np.sin(np.radians(inc)))
    weight = tool + w * pos[..., 2] / 1000.0
    return np.maximum(weight - np.sign(velocity_m_s) * drag, 0.05)


def counter_depth(winch: Winch, md_m: ArrayLike, tension: ArrayLike) -> NDArray:
    """What the depth counter reads with the probe at ``md_m`` under surface tension, m."""
    md = np.asarray(md_m, dtype=float)
    stretch = winch.stretch_m_per_km_kn * md / 1000.0 * 0.5 * (tension + winch.tool_weight_kn)
    return winch.offset_m + (1.0 + winch.scale_error) * (md - stretch)


def depth_log(
    well: Well, run: RunPlan, winch: Winch, rng: np.random.Generator, tail_s: float = 60.0
) -> dict[str, list]:
    """Rows of ``depth_log.csv`` (``time,depth_m,tension_kn,speed_m_s``) every
    ``sample_s`` from the start of the run until ``tail_s`` after the probe is out."""
    t = np.arange(0.0, run.end_s + tail_s, winch.sample_s)
    md = depth_at(run, t)
    velocity = np.gradient(md, t)
    true_tension = tension_kn(well, winch, md, velocity)
    depth = counter_depth(winch, md, true_tension)
    tension = true_tension + rng.normal(0.0, winch.tension_noise_kn, t.shape)
    speed = np.gradient(depth, t)
    start = run.start_time
    return {
        "time": [format_time(start + timedelta(seconds=float(s))) for s in t],
        "depth_m": np.round(depth, 2).tolist(),
        "tension_kn": np.round(tension, 3).tolist(),
        "speed_m_s": np.round(speed, 3).tolist(),
    }


LOG_FORMATS = {"depth_m": ".2f", "tension_kn": ".3f", "speed_m_s": ".3f"}
"""Column formats of ``depth_log.csv``: the counter's cm, the load cell's N."""
