"""The PT100 chain: Callendar–Van Dusen, the MAX31865 reading and the per-probe calibration.

The firmware (``firmware/core/src/rtd.c``, ``max31865.c``) reads the converter's 15-bit
code, takes R = code / 32768 · R_ref (R_ref = 430 Ω nominal) and T_raw from R by the
Callendar–Van Dusen equation with the IEC 60751 coefficients (R0 = 100 Ω):

    R(t) = R0 · (1 + A·t + B·t² + C·(t − 100)·t³),   C only below 0 °C

then applies the per-probe correction ``T = gain · T_raw + offset`` (``rtd_gain``,
``rtd_offset_c`` of the configuration). Here the same formulas in numpy, a simulated
converter (code truncation, a reference resistor off its nominal value, a probe whose
R0, A and B deviate within its class) and the fit of that correction from two or more
reference points (least squares; exact with two), optionally with the probe's own CVD
R0, A and B (three or more points).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InputError

CVD_A = 3.9083e-3
CVD_B = -5.775e-7
CVD_C = -4.183e-12
"""IEC 60751 coefficients, 1/°C, 1/°C², 1/°C⁴."""
R0_OHM = 100.0
R_REF_OHM = 430.0
"""Nominal PT100 and reference resistances of the board, Ω."""
FULL_SCALE = 32768
"""The MAX31865's 15-bit code: R / R_ref · 32768, truncated."""
RATED_MIN_C, RATED_MAX_C = -50.0, 400.0
"""The firmware's rated range: a reading outside it is flagged RANGE, never stored."""
GAIN_LIMITS = (0.9, 1.1)
"""The gains the firmware's configuration accepts."""
NEWTON_STEPS = 8


def cvd_resistance(
    t_c: ArrayLike, r0: float = R0_OHM, a: float = CVD_A, b: float = CVD_B, c: float = CVD_C
) -> NDArray:
    """Resistance (Ω) of a platinum RTD at each temperature (°C), Callendar–Van Dusen."""
    t = np.asarray(t_c, dtype=float)
    poly = 1.0 + a * t + b * t * t + np.where(t < 0.0, c * (t - 100.0) * t**3, 0.0)
    return r0 * poly


def cvd_temperature(
    r_ohm: ArrayLike, r0: float = R0_OHM, a: float = CVD_A, b: float = CVD_B, c: float = CVD_C
) -> NDArray:
    """Temperature (°C) of each resistance (Ω): the inverse of :func:`cvd_resistance`.

    As the firmware: the quadratic root at and above 0 °C (R ≥ R0), Newton steps on the
    full equation below.
    """
    ratio = np.asarray(r_ohm, dtype=float) / r0
    disc = np.maximum(a * a - 4.0 * b * (1.0 - ratio), 0.0)
    t = (-a + np.sqrt(disc)) / (2.0 * b)
    cold = t < 0.0
    for _ in range(NEWTON_STEPS):
        f = 1.0 + a * t + b * t * t + np.where(cold, c * (t - 100.0) * t**3, 0.0) - ratio
        df = a + 2.0 * b * t + np.where(cold, c * (4.0 * t**3 - 300.0 * t * t), 0.0)
        t = t - f / df
    return t


def code_temperature(code: ArrayLike, r_ref_ohm: float = R_REF_OHM, r0: float = R0_OHM) -> NDArray:
    """The firmware's uncorrected temperature (°C) of each 15-bit converter code."""
    return cvd_temperature(np.asarray(code, dtype=float) / FULL_SCALE * r_ref_ohm, r0)


@dataclass(frozen=True)
class Converter:
    """A PT100 on a MAX31865: the probe's true CVD constants and the board's true R_ref."""

    r0_ohm: float = R0_OHM
    a: float = CVD_A
    b: float = CVD_B
    r_ref_ohm: float = R_REF_OHM

    @classmethod
    def random(
        cls,
        rng: np.random.Generator,
        r_ref_tolerance: float = 1e-3,
        r0_tolerance_ohm: float = 0.06,
        a_tolerance: float = 1e-3,
        b_tolerance: float = 1e-2,
    ) -> Converter:
        """A board and probe within tolerance: R_ref within ±0.1 %, R0 within ±0.06 Ω
        (IEC 60751 class A), A within ±0.1 % and B within ±1 % (uniform)."""
        u = [float(x) for x in rng.uniform(-1.0, 1.0, 4)]
        return cls(
            R0_OHM + u[0] * r0_tolerance_ohm,
            CVD_A * (1.0 + u[1] * a_tolerance),
            CVD_B * (1.0 + u[2] * b_tolerance),
            R_REF_OHM * (1.0 + u[3] * r_ref_tolerance),
        )

    def codes(self, t_c: ArrayLike) -> NDArray:
        """The converter's 15-bit code at each true temperature (°C): truncated, clipped."""
        r = cvd_resistance(t_c, self.r0_ohm, self.a, self.b)
        return np.clip(np.floor(r / self.r_ref_ohm * FULL_SCALE), 0, FULL_SCALE - 1)

    def reading(self, t_c: ArrayLike) -> NDArray:
        """The firmware's uncorrected temperature at each true temperature, °C."""
        return code_temperature(self.codes(t_c))


@dataclass(frozen=True)
class RtdCalibration:
    """A fitted correction ``T = gain · T_raw + offset`` and, optionally, the probe's CVD."""

    offset_c: float
    gain: float
    residuals_c: NDArray
    cvd: dict[str, float] | None = None

    @property
    def max_residual_c(self) -> float:
        """Largest |reference − corrected reading| at the calibration points, °C."""
        return float(np.max(np.abs(self.residuals_c)))

    def correct(self, raw_c: ArrayLike) -> NDArray:
        """The corrected temperature, as the firmware computes it, °C."""
        return self.gain * np.asarray(raw_c, dtype=float) + self.offset_c


def check_raw(raw_c: NDArray, source: str, field: str, lines: ArrayLike | None = None) -> None:
    """Raise InputError at the first raw temperature outside the firmware's rated range."""
    bad = np.flatnonzero(~((raw_c >= RATED_MIN_C) & (raw_c <= RATED_MAX_C)))
    if bad.size:
        k = int(bad[0])
        line = None if lines is None else int(np.asarray(lines)[k])
        raise InputError(
            f"PT100 reading {raw_c[k]:.2f} degC is outside the converter's rated range "
            f"{RATED_MIN_C:g} to {RATED_MAX_C:g} degC (open or shorted probe?)",
            source,
            line,
            field,
        )


def fit_correction(
    ref_c: ArrayLike, raw_c: ArrayLike, fit_cvd: bool = False, source: str = "<points>"
) -> RtdCalibration:
    """Fit ``gain`` and ``offset`` so that gain·raw + offset matches the reference.

    Two points give the exact line, more the least-squares one. With ``fit_cvd`` (three
    or more points) the probe's R0, A, B are fitted too: the resistances the firmware
    inferred (R_ref nominal) against R0·(1 + A·t + B·t²) at the reference temperatures,
    which also absorbs the reference resistor's error into R0. Raises InputError on too
    few points, coincident readings or a gain the firmware would refuse.
    """
    ref = np.asarray(ref_c, dtype=float)
    raw = np.asarray(raw_c, dtype=float)
    if ref.size < 2:
        raise InputError(f"needs at least two points, got {ref.size}", source)
    if np.ptp(raw) < 1.0:
        raise InputError("the points' readings are less than 1 degC apart: no gain", source)
    design = np.column_stack([raw, np.ones_like(raw)])
    (gain, offset), *_ = np.linalg.lstsq(design, ref, rcond=None)
    if not GAIN_LIMITS[0] <= gain <= GAIN_LIMITS[1]:
        raise InputError(
            f"fitted gain {gain:.6f} is outside the firmware's {GAIN_LIMITS[0]}–"
            f"{GAIN_LIMITS[1]}: wrong points or a faulty probe",
            source,
        )
    cvd = None
    if fit_cvd:
        if ref.size < 3 or np.unique(np.round(ref, 1)).size < 3:
            raise InputError("a CVD fit needs three or more distinct temperatures", source)
        if np.any(ref < 0.0):
            raise InputError("the CVD fit uses points at or above 0 degC only", source)
        r = cvd_resistance(raw)
        vander = np.column_stack([np.ones_like(ref), ref, ref * ref])
        (c0, c1, c2), *_ = np.linalg.lstsq(vander, r, rcond=None)
        fitted = cvd_temperature(r, c0, c1 / c0, c2 / c0)
        cvd = {
            "r0_ohm": float(c0),
            "a": float(c1 / c0),
            "b": float(c2 / c0),
            "max_residual_c": float(np.max(np.abs(fitted - ref))),
        }
    return RtdCalibration(float(offset), float(gain), ref - (gain * raw + offset), cvd)
