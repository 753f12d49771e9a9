"""``boretrace plan chamber``: the chamber temperatures and programme of a thermal calibration."""

from __future__ import annotations

import click

from ..calibration.design import DESIGNS, d_criterion, design_steps, schedule
from .common import Integer, Number, fail_cleanly

TEMPERATURE = Number(-100.0, 300.0, unit="degC")
DAY_S = 86400.0

# one 24-point table (120 s per point + 60 s handling) and six turns (60 s + 30 s)
MEASURE_S = 24 * (120.0 + 60.0) + 6 * (60.0 + 30.0)


@click.command("chamber")
@click.option(
    "--min", "lo", type=TEMPERATURE, default=-10.0, show_default=True, help="Lowest, degC."
)
@click.option(
    "--max", "hi", type=TEMPERATURE, default=85.0, show_default=True, help="Highest, degC."
)
@click.option(
    "--steps",
    type=Integer(3, 100),
    default=7,
    show_default=True,
    help="Number of chamber temperatures.",
)
@click.option(
    "--dwell",
    type=Number(0.0, 7 * DAY_S, unit="s"),
    default=3600.0,
    show_default=True,
    help="Soak at each step before measuring, s.",
)
@click.option(
    "--design",
    type=click.Choice(DESIGNS),
    default="chebyshev",
    show_default=True,
    help="Step placement (docs/thermal.md says why Chebyshev).",
)
@click.option(
    "--order",
    type=Integer(0, 3),
    default=2,
    show_default=True,
    help="Polynomial order expected, for the D-efficiency report.",
)
@click.option(
    "--ramp-rate",
    type=Number(0.0, 100.0, min_open=True, unit="degC/min"),
    default=1.0,
    show_default=True,
    help="Chamber ramp rate between steps, degC/min.",
)
@click.option(
    "--measure",
    type=Number(0.0, 7 * DAY_S, unit="s"),
    default=MEASURE_S,
    show_default=True,
    help="Measuring time per step (24 points and six turns), s.",
)
@click.option(
    "--start",
    type=TEMPERATURE,
    default=25.0,
    show_default=True,
    help="Chamber temperature at the start, degC.",
)
@fail_cleanly
def chamber(
    lo: float,
    hi: float,
    steps: int,
    dwell: float,
    design: str,
    order: int,
    ramp_rate: float,
    measure: float,
    start: float,
) -> None:
    """Print the chamber steps, their programme and the total chamber time."""
    from ..errors import InputError

    if not hi > lo:
        raise InputError(f"--max ({hi:g}) must exceed --min ({lo:g})", "--max")
    if steps < order + 2:
        raise InputError(
            f"{steps} steps cannot fit order {order} with a residual check: use at least "
            f"{order + 2}",
            "--steps",
        )
    temps = design_steps(lo, hi, steps, design)
    plan = schedule(temps, dwell, measure, ramp_rate, start)
    click.echo(f"{design} design, {steps} steps from {lo:g} to {hi:g} degC")
    click.echo("step  temp_c  start_h  ramp_min  dwell_min  measure_min")
    for k, s in enumerate(plan, start=1):
        click.echo(
            f"{k:>4}  {s.temp_c:6.1f}  {s.start_s / 3600:7.2f}  {s.ramp_s / 60:8.1f}  "
            f"{s.dwell_s / 60:9.1f}  {s.measure_s / 60:11.1f}"
        )
    last = plan[-1]
    total = last.start_s + last.ramp_s + last.dwell_s + last.measure_s
    others = {d: d_criterion(design_steps(lo, hi, steps, d), order, lo, hi) for d in DESIGNS}
    click.echo(
        f"D-criterion for order {order}: " + ", ".join(f"{d} {v:.3f}" for d, v in others.items())
    )
    click.echo(f"total chamber time: {total / 3600:.2f} h")


PLAN_COMMANDS = [chamber]
