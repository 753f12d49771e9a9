"""Human-readable calibration report: Markdown with PNG residual plots."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from ..fileio import atomic_open, write_text
from ..tables import POSITIONS
from . import Calibration

SENSORS = ("1", "2", "3")


def _table(header: list[str], rows: list[list[str]]) -> str:
    def cells(values: list[str]) -> str:
        return "| " + " | ".join(v.replace("|", "\\|") for v in values) + " |"

    lines = [cells(header), "|" + "---|" * len(header)]
    lines += [cells(r) for r in rows]
    return "\n".join(lines)


def _matrix(m: np.ndarray, fmt: str, row_names: list[str], col_names: list[str]) -> str:
    return _table(
        ["", *col_names],
        [[r, *(format(v, fmt) for v in row)] for r, row in zip(row_names, m, strict=True)],
    )


def plot_residuals(cal: Calibration, path: Path) -> None:
    """Residuals of the fit per position, heading and sensor: accelerometers and gyros."""
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    res = cal.fit
    x = np.arange(24)
    for ax, data, unit, name in (
        (axes[0], res.accel_residual_ug, "µg", "accelerometer"),
        (axes[1], res.gyro_residual_deg_h, "deg/h", "gyro"),
    ):
        for j in range(3):
            ax.plot(x, data[..., j].reshape(-1), "o-", ms=4, lw=0.8, label=f"{name} {j + 1}")
        ax.axhline(0.0, color="k", lw=0.6)
        for p in range(1, 6):
            ax.axvline(4 * p - 0.5, color="0.8", lw=0.6)
        ax.set_ylabel(f"residual ({unit})")
        ax.legend(loc="upper right", fontsize=8, ncol=3)
        ax.grid(alpha=0.3)
    axes[1].set_xticks(4 * np.arange(6) + 1.5, POSITIONS)
    axes[1].set_xlabel("position (four headings each)")
    fig.suptitle("Six-position fit residuals")
    fig.tight_layout()
    with atomic_open(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=110)
    plt.close(fig)


def plot_closure(cal: Calibration, path: Path) -> None:
    """Gravity and earth-rate closure of every calibrated point."""
    d = cal.diagnostics
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    x = np.arange(24)
    axes[0].bar(x, d.gravity_closure_ug.reshape(-1), color="tab:blue")
    axes[0].set_title("|f| − g (µg)")
    axes[1].bar(x, d.earth_rate_closure_deg_h.reshape(-1), color="tab:orange")
    axes[1].set_title("|ω| − ωe (deg/h)")
    for ax in axes:
        ax.set_xticks(4 * np.arange(6) + 1.5, POSITIONS)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    with atomic_open(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=110)
    plt.close(fig)


def write_report(cal: Calibration, folder: Path, inputs: dict[str, str]) -> Path:
    """Write ``calibration_report.md`` and its plots into ``folder``; return the page path."""
    folder.mkdir(parents=True, exist_ok=True)
    plot_residuals(cal, folder / "residuals.png")
    plot_closure(cal, folder / "closure.png")
    m, p, res, d, site = cal.model, cal.paper, cal.fit, cal.diagnostics, cal.site
    axes = ["X", "Y", "Z"]
    names = [f"axis {s}" for s in SENSORS]
    check_rows = [
        [
            c.status.upper(),
            c.limit.name,
            f"{c.value:.4g} {c.limit.unit}",
            c.where,
            f"{c.limit.warn:g} / {c.limit.fail:g}",
            c.limit.meaning,
        ]
        for c in d.checks
    ]
    diff = [
        (
            "accelerometer bias (pulses/s)",
            m.accel_bias - p.accel_bias,
            res.sigma["accelerometer.bias"],
        ),
        ("gyro bias (deg/h)", m.gyro_bias_deg_h - p.gyro_bias_deg_h, res.sigma["gyro.bias_deg_h"]),
        (
            "gyro scale diagonal (pulses/arcsec)",
            np.diag(m.gyro_scale - p.gyro_scale),
            np.diag(res.sigma["gyro.scale"]),
        ),
        (
            "gyro g-sensitivity diagonal (deg/h/g)",
            np.diag(m.gyro_g_sensitivity_deg_h_per_g - p.gyro_g_sensitivity_deg_h_per_g),
            np.diag(res.sigma["gyro.g_sensitivity_deg_h_per_g"]),
        ),
    ]
    text = f"""# Calibration report

**Overall: {cal.status.upper()}** — primary method: `{cal.method}`
(`wls` = weighted least squares over all 24 points; `paper` = closed form, eqs. 45–58).

- Six-position table: `{inputs.get("six_position", "")}`
- Rotation table: `{inputs.get("rotation", "")}`
- Site: latitude {site.latitude_deg:.6f}°, height {site.height_m:.1f} m,
  gravity {site.gravity_ms2:.6f} m/s² ({"measured" if site.gravity_measured else "WGS84 normal"}),
  earth rate {site.earth_rate_deg_h:.6f} deg/h (ωe·cos L = {site.horizontal_rate_deg_h:.4f},
  ωe·sin L = {site.vertical_rate_deg_h:.4f} deg/h)
- Turntable heading sense found by the fit: {
        "clockwise" if res.heading_sense > 0 else "counter-clockwise"
    } seen from above

## Checks

{_table(["status", "rule", "worst", "where", "warn / fail above", "meaning"], check_rows)}

## Coefficients ({cal.method})

Accelerometer bias K0 (pulses/s): {
        ", ".join(
            f"{v:.4f} ± {s:.4f}"
            for v, s in zip(m.accel_bias, res.sigma["accelerometer.bias"], strict=True)
        )
    }

Accelerometer scale (pulses/s per m/s², row j = [KX, KY, KZ]):

{_matrix(m.accel_scale, ".6f", names, axes)}

Gyro scale (pulses per arcsecond, row i = [KX, KY, KZ]):

{_matrix(m.gyro_scale, ".8f", names, axes)}

Gyro bias D0 (deg/h): {
        ", ".join(
            f"{v:.5f} ± {s:.5f}"
            for v, s in zip(m.gyro_bias_deg_h, res.sigma["gyro.bias_deg_h"], strict=True)
        )
    }

Gyro g-sensitivity (deg/h per g, row i = [DX, DY, DZ]):

{_matrix(m.gyro_g_sensitivity_deg_h_per_g, ".5f", names, axes)}

Noise estimated from the residuals: gyro ARW {
        ", ".join(f"{v:.5f}" for v in res.gyro_density_deg_h_rts / 60)
    } deg/√h;
accelerometer {", ".join(f"{v:.2f}" for v in res.accel_density_ms2_rts / 9.80665e-6)} µg/√Hz.

## Misalignment (arcsec)

Row: sensor axis; columns: angle toward body X, Y, Z; the diagonal is the total angle
from the nominal axis.

Accelerometers:

{_matrix(d.accel_misalignment_arcsec, ".1f", names, axes)}

Gyros:

{_matrix(d.gyro_misalignment_arcsec, ".1f", names, axes)}

## Scale-factor asymmetry (ppm)

{
        _table(
            ["", *names],
            [
                ["accelerometer (+g vs −g)", *(f"{v:.1f}" for v in d.accel_asymmetry_ppm)],
                ["gyro (+360° vs −360°)", *(f"{v:.1f}" for v in d.gyro_asymmetry_ppm)],
            ],
        )
    }

## Per position

{
        _table(
            [
                "position",
                "levelling (arcmin)",
                "horizontal ωe (deg/h)",
                "accel residual sd (µg)",
                "gyro residual sd (deg/h)",
            ],
            [
                [
                    pos,
                    f"{d.levelling_arcmin[k]:.2f}",
                    f"{d.horizontal_rate_deg_h[k]:.4f}",
                    ", ".join(f"{v:.2f}" for v in d.accel_residual_sd_ug[k]),
                    ", ".join(f"{v:.4f}" for v in d.gyro_residual_sd_deg_h[k]),
                ]
                for k, pos in enumerate(POSITIONS)
            ],
        )
    }

![fit residuals](residuals.png)

![closure](closure.png)

## Closed form vs fit (wls − paper, with the fit's 1σ)

{
        _table(
            ["quantity", "axis 1", "axis 2", "axis 3"],
            [
                [n, *(f"{v:.3g} ({s:.2g})" for v, s in zip(dv, sv, strict=True))]
                for n, dv, sv in diff
            ],
        )
    }

The closed form averages the headings and ignores the levelling error's leak of
horizontal earth rate into the up axis (it lands in the g-sensitivities) and any
difference in turn durations (it lands in the gyro scale).
"""
    page = folder / "calibration_report.md"
    write_text(page, text)
    return page
