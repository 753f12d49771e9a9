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
from .sim.compare import angle_errors, summarize
from .tables import Column, read_table

PAPER_INC_DEG = 0.15
PAPER_AZI_DEG = 1.5


def run_demo(out_dir: Path, seed: int, latitude: float, echo: Callable[[str], None]) -> None:
    from .cli import main

    height = 100.0
    site = [f"--latitude={latitude}", f"--height={height}"]
    cal_dir, survey_dir = out_dir / "calibration", out_dir / "survey"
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
            "--count=60",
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
    duration, arw = 60.0, 0.005
    limit = arw * 60.0 / np.sqrt(duration) / Site(latitude, height).horizontal_rate_deg_h
    limit_deg = float(np.degrees(limit))
    echo("")
    echo(f"Accuracy against truth at latitude {latitude} deg (60 stations, 60 s each):")
    echo(f"{'angle':<22}{'n':>4}{'RMS':>10}{'P95':>10}{'max':>10}   paper spec")
    spec = {"inc_deg": f"±{PAPER_INC_DEG}", "azi_deg": f"±{PAPER_AZI_DEG} (inc > 3)"}
    label = {
        "inc_deg": "inclination",
        "azi_deg": "azimuth (inc >= 3)",
        "gtf_deg": "gravity toolface",
        "gyro_tf_deg": "gyro toolface (inc<3)",
    }
    for name, err in errors.items():
        s = summarize(err)
        echo(
            f"{label[name]:<22}{s['n']:>4}{s['rms']:>10.4f}{s['p95']:>10.4f}{s['max']:>10.4f}"
            f"   {spec.get(name, '')}"
        )
    azi = summarize(errors["azi_deg"])
    echo(
        f"azimuth noise limit (gyro noise over 60 s / (we cos L)): {limit_deg:.4f} deg; "
        f"RMS / limit = {azi['rms'] / limit_deg:.2f}"
    )
    ok = summarize(errors["inc_deg"])["p95"] < PAPER_INC_DEG and azi["p95"] < PAPER_AZI_DEG
    echo(f"paper accuracy met at 95 %: {'yes' if ok else 'NO'}; files in {out_dir}")
