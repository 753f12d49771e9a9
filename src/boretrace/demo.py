"""``boretrace demo``: the main job on the built-in virtual instrument.

Runs the same commands a user would (simulate a calibration, calibrate, simulate a
survey with the same probe, solve) and prints the survey's accuracy against the
virtual probe's truth next to the paper's figures and the noise limit.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from .earth import Site
from .sim.compare import accuracy_lines, angle_errors, summarize
from .sim.scenario import read_truth
from .tables import Column, read_table, write_table

PAPER_INC_DEG = 0.15
PAPER_AZI_DEG = 1.5
STATIONS = 60
DURATION_S = 60.0


def run_demo(out_dir: Path, seed: int, latitude: float, echo: Callable[[str], None]) -> None:
    from .cli import main

    height = 100.0
    site = [f"--latitude={latitude}", f"--height={height}"]
    cal_dir, survey_dir = out_dir / "calibration", out_dir / "survey"
    attitudes = survey_dir / "attitudes.csv"
    rng = np.random.default_rng(seed)
    inc = np.concatenate([rng.uniform(0.2, 2.8, 6), rng.uniform(3.0, 90.0, STATIONS - 6)])
    write_table(
        attitudes,
        {
            "inc_deg": inc,
            "azi_deg": rng.uniform(0, 360, STATIONS),
            "gtf_deg": rng.uniform(0, 360, STATIONS),
        },
    )
    steps = [
        ["simulate", "calibration", *site, f"--seed={seed}", "-o", str(cal_dir)],
        [
            "calibrate",
            str(cal_dir / "six_position.csv"),
            str(cal_dir / "rotation.csv"),
            *site,
            "-o",
            str(cal_dir / "cal.json"),
        ],
        [
            "simulate",
            "stations",
            *site,
            f"--seed={seed + 1}",
            f"--attitudes={attitudes}",
            f"--duration={DURATION_S:g}",
            "--sample-rate=10",
            f"--probe={cal_dir / 'truth.json'}",
            "-o",
            str(survey_dir),
        ],
        [
            "solve",
            str(survey_dir / "stations.csv"),
            f"--cal={cal_dir / 'cal.json'}",
            *site,
            "-o",
            str(survey_dir / "survey.csv"),
        ],
    ]
    for args in steps:
        echo("$ boretrace " + " ".join(args))
        main.main(args, standalone_mode=False)

    solved = read_table(
        survey_dir / "survey.csv",
        [Column(c) for c in ("inc_deg", "azi_deg", "gtf_deg", "gyro_tf_deg")],
    )
    truth = read_table(
        survey_dir / "truth.csv",
        [Column(c) for c in ("inc_deg", "azi_deg", "gtf_deg", "gyro_tf_deg")],
    )
    errors = angle_errors(solved.columns, truth.columns)
    _, noise = read_truth(cal_dir / "truth.json")
    rate_noise = noise.gyro_density_deg_h_rts / np.sqrt(DURATION_S)
    limit_deg = float(np.degrees(rate_noise / Site(latitude, height).horizontal_rate_deg_h))
    echo("")
    echo(
        f"Accuracy against truth at latitude {latitude} deg ({STATIONS} stations, "
        f"{DURATION_S:g} s each):"
    )
    notes = {"inc_deg": f"paper: ±{PAPER_INC_DEG}", "azi_deg": f"paper: ±{PAPER_AZI_DEG}"}
    for line in accuracy_lines(errors, notes):
        echo(line)
    azi = summarize(errors["azi_deg"])
    echo(
        f"azimuth noise limit (gyro noise over {DURATION_S:g} s / (we cos L)): "
        f"{limit_deg:.4f} deg; RMS / limit = {azi['rms'] / limit_deg:.2f} "
        "(one probe: bench/accuracy.py runs many)"
    )
    ok = summarize(errors["inc_deg"])["p95"] < PAPER_INC_DEG and azi["p95"] < PAPER_AZI_DEG
    echo(f"paper accuracy met at 95 %: {'yes' if ok else 'NO'}; files in {out_dir}")
