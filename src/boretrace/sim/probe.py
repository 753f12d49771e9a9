"""Virtual probe: true sensor coefficients and the noise that the sensors add.

Noise per sensor axis is white (gyro angle random walk, accelerometer velocity random
walk) plus bias instability modelled as a first-order Gauss–Markov process sampled at
each record's mid-time. Averaging a white rate over ``T`` seconds leaves a standard
deviation of ``density / sqrt(T)``, which is how the averaging time drives the noise.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

from ..earth import STANDARD_GRAVITY
from ..sensors import SensorModel

ARCSEC = np.pi / (180.0 * 3600.0)


@dataclass(frozen=True)
class NoiseSpec:
    """Sensor noise. Defaults: a navigation-grade FOG and a quartz-flexure accelerometer.

    gyro_arw_deg_rth    angle random walk, deg/√h (0.005: a 1 km-coil FOG)
    gyro_bi_deg_h       bias instability, 1σ deg/h (0.005)
    accel_vrw_ug_rthz   white-noise density, µg/√Hz (10: quartz flexure, e.g. QA-2000 class)
    accel_bi_ug         bias instability, 1σ µg (5)
    bias_corr_s         correlation time of the bias instability, s
    """

    gyro_arw_deg_rth: float = 0.005
    gyro_bi_deg_h: float = 0.005
    accel_vrw_ug_rthz: float = 10.0
    accel_bi_ug: float = 5.0
    bias_corr_s: float = 600.0

    @property
    def gyro_density_deg_h_rts(self) -> float:
        """White gyro rate noise density, (deg/h)·√s: σ over T seconds is this / √T."""
        return self.gyro_arw_deg_rth * 60.0

    @property
    def accel_density_ms2_rts(self) -> float:
        """White accelerometer noise density, (m/s²)·√s."""
        return self.accel_vrw_ug_rthz * 1e-6 * STANDARD_GRAVITY

    def to_dict(self) -> dict[str, float]:
        return asdict(self)

    @classmethod
    def quiet(cls) -> NoiseSpec:
        """White noise only, no bias instability: the case the noise limit describes."""
        return cls(gyro_bi_deg_h=0.0, accel_bi_ug=0.0)


def random_probe(rng: np.random.Generator) -> SensorModel:
    """A plausible probe: scale factors within ±2 %, misalignments up to ~0.1°, biases."""
    accel_nominal = 10000.0 / STANDARD_GRAVITY  # 10 000 pulses/s per g
    gyro_nominal = 1.5  # pulses per arcsecond
    accel_scale = accel_nominal * (
        np.diag(1.0 + rng.uniform(-0.02, 0.02, 3)) + rng.normal(0.0, 1e-3, (3, 3)) * (1 - np.eye(3))
    )
    gyro_scale = gyro_nominal * (
        np.diag(1.0 + rng.uniform(-0.02, 0.02, 3)) + rng.normal(0.0, 1e-3, (3, 3)) * (1 - np.eye(3))
    )
    return SensorModel(
        accel_bias=rng.normal(0.0, 3e-3, 3) * STANDARD_GRAVITY * accel_nominal,  # ~3 mg
        accel_scale=accel_scale,
        gyro_scale=gyro_scale,
        gyro_bias_deg_h=rng.normal(0.0, 0.5, 3),
        gyro_g_sensitivity_deg_h_per_g=rng.normal(0.0, 0.05, (3, 3)),
    )


@dataclass
class NoiseSource:
    """Draws the noise of one powered session (a calibration run, a survey run).

    The bias-instability states persist across records of the session, so that
    neighbouring records share most of their slowly-wandering bias.
    """

    spec: NoiseSpec
    rng: np.random.Generator

    def __post_init__(self) -> None:
        self._t_last: float | None = None
        self._gyro_bi = self.rng.normal(0.0, self.spec.gyro_bi_deg_h, 3)
        self._accel_bi = self.rng.normal(0.0, self.spec.accel_bi_ug * 1e-6, 3) * STANDARD_GRAVITY

    def _advance(self, t_s: float) -> None:
        if self._t_last is not None:
            phi = np.exp(-max(t_s - self._t_last, 0.0) / self.spec.bias_corr_s)
            spread = np.sqrt(1.0 - phi**2)
            self._gyro_bi = phi * self._gyro_bi + spread * self.rng.normal(
                0.0, self.spec.gyro_bi_deg_h, 3
            )
            self._accel_bi = phi * self._accel_bi + spread * self.rng.normal(
                0.0, self.spec.accel_bi_ug * 1e-6 * STANDARD_GRAVITY, 3
            )
        self._t_last = t_s

    def rate_error(self, t_mid_s: float, duration_s: float) -> tuple[NDArray, NDArray]:
        """Mean error over a record: (gyro deg/h, accelerometer m/s²) in each sensor axis."""
        self._advance(t_mid_s)
        root_t = np.sqrt(duration_s)
        gyro = self._gyro_bi + self.rng.normal(0.0, self.spec.gyro_density_deg_h_rts / root_t, 3)
        accel = self._accel_bi + self.rng.normal(0.0, self.spec.accel_density_ms2_rts / root_t, 3)
        return gyro, accel


def noisy_outputs(
    probe: SensorModel,
    noise: NoiseSource,
    rate_deg_h: NDArray,
    specific_force: NDArray,
    t_mid_s: float,
    duration_s: float,
) -> tuple[NDArray, NDArray]:
    """Mean (gyro, accelerometer) outputs in pulses/s over one record.

    Noise enters in each sensor's own axis (rate units), then through its scale.
    """
    gyro_err, accel_err = noise.rate_error(t_mid_s, duration_s)
    gyro = probe.gyro_output(rate_deg_h, specific_force) + probe.gyro_equivalent * gyro_err
    accel = probe.accel_output(specific_force) + probe.accel_equivalent * accel_err
    return gyro, accel


SENSOR_COLUMNS = ("g1", "g2", "g3", "a1", "a2", "a3")


def new_rows(*names: str) -> dict[str, list]:
    """Empty table columns ``names`` followed by the six sensor columns."""
    return {name: [] for name in (*names, *SENSOR_COLUMNS)}


def append_outputs(rows: dict[str, list], gyro: NDArray, accel: NDArray | None = None) -> None:
    """Append one record's sensor values to the g1..g3 (and a1..a3) columns."""
    values = gyro if accel is None else np.concatenate([gyro, accel])
    for name, value in zip(SENSOR_COLUMNS, values, strict=False):
        rows[name].append(float(value))
