"""What changes in the probe between its calibration, its in-run and its out-run.

- **Housing misalignment**: the sensor block sits tilted in the housing by small angles
  about the housing's x and y axes (deg) compared with how it sat on the turntable (the
  insert knocked, a centraliser worn): in the hole the block sees M·ω and M·f instead of
  the housing's ω and f. The inclination error then follows the toolface, so in- and
  out-run stations at other toolfaces disagree.
- **Run-to-run bias change**: from ``after_s`` (s after the run's start; by default the
  arrival at TD) the gyro biases are off by ``gyro_bias_change_deg_h`` and the
  accelerometer biases by ``accel_bias_change_ug`` (a shift after the heat soak at TD).

Both are truth only: the calibration knows nothing of them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

from ..earth import STANDARD_GRAVITY
from ..sensors import SensorModel


@dataclass(frozen=True)
class ProbeChanges:
    """A housing misalignment and a bias change from ``after_s`` on (module docstring)."""

    misalignment_deg: tuple[float, float] = (0.0, 0.0)
    gyro_bias_change_deg_h: tuple[float, float, float] = (0.0, 0.0, 0.0)
    accel_bias_change_ug: tuple[float, float, float] = (0.0, 0.0, 0.0)
    after_s: float | None = None

    @classmethod
    def random(
        cls,
        rng: np.random.Generator,
        misalignment_deg: float,
        gyro_deg_h: float,
        accel_ug: float,
        after_s: float | None = None,
    ) -> ProbeChanges:
        """Normal changes with these 1σ per axis."""
        return cls(
            tuple(float(x) for x in rng.normal(0.0, misalignment_deg, 2)),
            tuple(float(x) for x in rng.normal(0.0, gyro_deg_h, 3)),
            tuple(float(x) for x in rng.normal(0.0, accel_ug, 3)),
            after_s,
        )

    def rotation(self) -> NDArray:
        """Housing → sensor block rotation M (small angles about x, then y)."""
        ax, ay = np.radians(self.misalignment_deg)
        rx = np.array([[1, 0, 0], [0, np.cos(ax), np.sin(ax)], [0, -np.sin(ax), np.cos(ax)]])
        ry = np.array([[np.cos(ay), 0, -np.sin(ay)], [0, 1, 0], [np.sin(ay), 0, np.cos(ay)]])
        return ry @ rx

    def sensed(self, rate_deg_h: NDArray, force_ms2: NDArray) -> tuple[NDArray, NDArray]:
        """What the misaligned block senses of the housing's rate and specific force."""
        m = self.rotation()
        return m @ rate_deg_h, m @ force_ms2

    def bias_outputs(self, probe: SensorModel, t_s: float) -> tuple[NDArray, NDArray]:
        """Output offsets (gyro, accelerometer; pulses/s) of the bias change at ``t_s``."""
        if self.after_s is None or t_s < self.after_s:
            return np.zeros(3), np.zeros(3)
        gyro = probe.gyro_equivalent * np.asarray(self.gyro_bias_change_deg_h)
        accel_ms2 = np.asarray(self.accel_bias_change_ug) * 1e-6 * STANDARD_GRAVITY
        return gyro, probe.accel_equivalent * accel_ms2

    def to_dict(self) -> dict[str, object]:
        """For ``job_truth.json``."""
        return asdict(self)
