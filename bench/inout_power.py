"""Power of the in/out statistical test on the virtual probe (job.field_qc, sim.inout_trial).

For each condition, N seeds: a random well and probe surveyed in (every 50 m to 1500 m)
and out (every 100 m), 14 pairs, at 34 deg N; the change (a housing misalignment or a
gyro bias step at TD) or none. Printed per condition: how often the chi-square test
flags the run and how often the fixed tolerances (0.23 deg inclination, 1 deg azimuth)
do, with two sets of priors:

  model   the job's defaults: the boretrace-fog error model's magnitudes
  matched the virtual probe's own noise (bias instability 0.005 deg/h, 5 ug, a perfect
          calibration: no residual bias) and no expected misalignment

Usage: python bench/inout_power.py [--trials N]
"""

from __future__ import annotations

import argparse

from boretrace.job.field_qc import QcSettings
from boretrace.sim.changes import ProbeChanges
from boretrace.sim.inout_trial import flag_rate, grade, simulate

CONDITIONS = {
    "clean": ProbeChanges(),
    "misalignment 0.05 deg": ProbeChanges((0.05, 0.0)),
    "misalignment 0.1 deg": ProbeChanges((0.1, 0.0)),
    "misalignment 0.2 deg": ProbeChanges((0.2, 0.0)),
    "gyro bias step 0.05 deg/h": ProbeChanges(gyro_bias_change_deg_h=(0.05, 0.05, 0.05)),
    "gyro bias step 0.1 deg/h": ProbeChanges(gyro_bias_change_deg_h=(0.1, 0.1, 0.1)),
    "gyro bias step 0.2 deg/h": ProbeChanges(gyro_bias_change_deg_h=(0.2, 0.2, 0.2)),
}
PRIORS = {
    "model": QcSettings(),
    "matched": QcSettings(
        gyro_bias_deg_h=0.0,
        gyro_random_deg_h=0.005,
        accel_bias_ug=0.0,
        accel_random_ug=5.0,
        misalignment_deg=0.0,
    ),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=50)
    args = parser.parse_args()
    print(f"{'condition':28s} " + " ".join(f"{p + ' chi2':>12s} {p + ' tol':>11s}" for p in PRIORS))
    for name, change in CONDITIONS.items():
        surveys = [simulate(seed, change) for seed in range(args.trials)]
        cells = []
        for settings in PRIORS.values():
            test, tol = flag_rate([grade(s, settings) for s in surveys])
            cells.append(f"{test:12.0%} {tol:11.0%}")
        print(f"{name:28s} " + " ".join(cells), flush=True)


if __name__ == "__main__":
    main()
