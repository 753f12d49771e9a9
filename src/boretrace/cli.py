"""The ``boretrace`` command line. Every command has ``--help``.

Bad input exits with status 2 and one line naming the file, line and field; no
output file is written unless the whole command succeeded.
"""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from . import __version__
from .commands.common import (
    fail_cleanly,
    make_site,
    out_dir_option,
    out_file_option,
    parse_pair,
    quiet_noise_option,
    site_options,
)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="boretrace")
def main() -> None:
    """boretrace: calibration, survey solution and a virtual instrument for a north-seeking
    FOG borehole survey tool. Angles in degrees, azimuths from true north."""


@main.group()
def simulate() -> None:
    """Make tables with the virtual probe (known coefficients, realistic noise)."""


@simulate.command("calibration")
@site_options
@click.option("--seed", type=int, default=1, show_default=True, help="Random seed.")
@click.option(
    "--duration",
    type=click.FloatRange(min=1.0),
    default=120.0,
    show_default=True,
    help="Dwell at each of the 24 points, s.",
)
@click.option(
    "--turn-durations",
    default="60,60",
    show_default=True,
    help="Durations of the + and - turns, s (unequal allowed), as PLUS,MINUS.",
)
@click.option(
    "--level-error",
    type=click.FloatRange(min=0.0),
    default=None,
    help="Turntable levelling error, arcmin (default: random up to 6).",
)
@quiet_noise_option
@out_dir_option
@fail_cleanly
def simulate_calibration(
    latitude: float,
    height: float,
    gravity: float | None,
    seed: int,
    duration: float,
    turn_durations: str,
    level_error: float | None,
    quiet_noise: bool,
    out_dir: Path,
) -> None:
    """Write six_position.csv, rotation.csv and truth.json for a random virtual probe."""
    from .sim import scenario

    site = make_site(latitude, height, gravity)
    turns = parse_pair(
        turn_durations,
        "--turn-durations",
        lambda a, b: min(a, b) > 0,
        "two positive durations PLUS,MINUS",
    )
    scenario.write_calibration(out_dir, site, seed, duration, turns, level_error, quiet_noise)
    click.echo(f"wrote {out_dir}/six_position.csv, rotation.csv, truth.json")


@simulate.command("stations")
@site_options
@click.option(
    "--probe",
    "probe_file",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="truth.json of `simulate calibration` (default: a new probe).",
)
@click.option("--seed", type=int, default=2, show_default=True, help="Random seed.")
@click.option(
    "--count",
    type=click.IntRange(min=1),
    default=50,
    show_default=True,
    help="Number of random attitudes (ignored with --attitudes).",
)
@click.option(
    "--attitudes",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="CSV with inc_deg,azi_deg,gtf_deg per station.",
)
@click.option(
    "--inc-range",
    default="0,90",
    show_default=True,
    help="Inclination range of random attitudes, MIN,MAX degrees.",
)
@click.option(
    "--duration",
    type=click.FloatRange(min=1.0),
    default=60.0,
    show_default=True,
    help="Averaging time at each station, s.",
)
@click.option(
    "--sample-rate",
    type=click.FloatRange(min=0.0, min_open=True),
    default=None,
    help="Also write each channel's sample spread at this rate, Hz (for the stationarity check).",
)
@quiet_noise_option
@out_dir_option
@fail_cleanly
def simulate_stations(
    latitude: float,
    height: float,
    gravity: float | None,
    probe_file: Path | None,
    seed: int,
    count: int,
    attitudes: Path | None,
    inc_range: str,
    duration: float,
    sample_rate: float | None,
    quiet_noise: bool,
    out_dir: Path,
) -> None:
    """Write stations.csv and truth.csv: the probe held still at known attitudes."""
    from .sim import scenario

    site = make_site(latitude, height, gravity)
    lo, hi = parse_pair(
        inc_range,
        "--inc-range",
        lambda a, b: 0 <= a <= b <= 180,
        "MIN,MAX with 0 <= MIN <= MAX <= 180",
    )
    scenario.write_stations(
        out_dir,
        site,
        seed,
        count,
        attitudes,
        (lo, hi),
        duration,
        probe_file,
        quiet_noise,
        sample_rate,
    )
    click.echo(f"wrote {out_dir}/stations.csv, truth.csv")


@main.command()
@click.argument("six_position", type=click.Path(dir_okay=False, path_type=Path))
@click.argument("rotation", type=click.Path(dir_okay=False, path_type=Path))
@site_options
@click.option(
    "--method",
    type=click.Choice(["wls", "paper"]),
    default="wls",
    show_default=True,
    help="Which calibration is written as primary (both are reported).",
)
@click.option(
    "--ramp",
    "ramps",
    type=click.Path(dir_okay=False, path_type=Path),
    multiple=True,
    help="Ramp run (station-format table, probe still while the chamber ramps) for the gyro "
    "bias term in the rate of temperature change; repeatable. Needs a multi-temperature table.",
)
@click.option(
    "--order",
    type=click.IntRange(0, 3),
    default=None,
    help="Polynomial order in temperature for every coefficient (default: chosen per "
    "coefficient from the data by BIC).",
)
@out_file_option("Output cal.json.")
@click.option(
    "--report",
    "report_dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Report folder (default: OUT's folder / calibration_report).",
)
@fail_cleanly
def calibrate(
    six_position: Path,
    rotation: Path,
    latitude: float,
    height: float,
    gravity: float | None,
    ramps: tuple[Path, ...],
    order: int | None,
    method: str,
    out_file: Path,
    report_dir: Path | None,
) -> None:
    """Calibrate from the six-position 24-point table and the ±360° rotation table.

    A six-position table with several chamber temperatures (``temp_c`` per row) gives a
    temperature model (the ``thermal`` block of cal.json); see docs/thermal.md."""
    from . import calibration
    from .calibration.data import rotation_data, six_position_data
    from .calibration.report import write_report
    from .calibration.thermal import (
        ROTATION_OVER_TEMPERATURE,
        calibrate_thermal,
        is_multi_temperature,
        thermal_document,
    )
    from .fileio import write_json
    from .tables import ROTATION, SIX_POSITION, STATIONS, read_table

    site = make_site(latitude, height, gravity)
    six_table = read_table(six_position, SIX_POSITION)
    inputs = {"six_position": str(six_position), "rotation": str(rotation)}
    if is_multi_temperature(six_table) or ramps or order is not None:
        rot_table = read_table(rotation, ROTATION_OVER_TEMPERATURE)
        ramp_tables = tuple(read_table(r, STATIONS) for r in ramps)
        thermal = calibrate_thermal(six_table, rot_table, site, method, order, ramp_tables)
        cal = thermal.reference
        doc = calibration.document(cal, inputs | {"ramps": [str(r) for r in ramps]})
        doc["thermal"] = thermal_document(thermal)
        doc["status"] = thermal.status
        status = thermal.status
    else:
        six = six_position_data(six_table)
        rot = rotation_data(read_table(rotation, ROTATION))
        cal = calibration.calibrate(six, rot, site, method)
        doc, thermal, status = calibration.document(cal, inputs), None, cal.status
    page = write_report(cal, report_dir or out_file.parent / "calibration_report", inputs, thermal)
    write_json(out_file, doc)
    for c in cal.diagnostics.checks:
        if c.status != "pass":
            click.echo(f"{c.status}: {c.limit.name} {c.value:.4g} {c.limit.unit} at {c.where}")
    if thermal is not None:
        lo, hi = thermal.model.range_c
        orders = {k: int(v.max()) for k, v in thermal.model.order.items()}
        click.echo(
            f"temperature model from {len(thermal.temps_c)} steps, {lo:.1f} to {hi:.1f} degC "
            f"({thermal.selection}); highest order per coefficient: {orders}"
        )
    click.echo(f"calibration {status}; wrote {out_file} and {page}")


@main.command()
@click.argument("stations", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--cal",
    "cal_file",
    type=click.Path(dir_okay=False, path_type=Path),
    required=True,
    help="cal.json from `boretrace calibrate`.",
)
@site_options
@out_file_option("Output survey.csv.")
@fail_cleanly
def solve(
    stations: Path,
    cal_file: Path,
    latitude: float,
    height: float,
    gravity: float | None,
    out_file: Path,
) -> None:
    """Solve a station table: inclination, true azimuth, toolface, σ and QC per station."""
    from .calfile import read_calibration, read_thermal
    from .survey import solve_table
    from .survey.files import noise_from_calibration, write_survey
    from .tables import STATIONS, read_table

    site = make_site(latitude, height, gravity)
    model, doc = read_calibration(cal_file)
    noise = noise_from_calibration(doc, str(cal_file))
    thermal = read_thermal(doc, str(cal_file))
    table = read_table(stations, STATIONS)
    result = solve_table(table, model, noise, site, thermal=thermal)
    write_survey(out_file, result)
    qc = np.asarray(result["qc"], dtype=str)
    counts = {s: int(np.sum(np.char.startswith(qc, s))) for s in ("pass", "warn", "fail")}
    if thermal is not None:
        outside = int(np.sum(thermal.outside(result["temp_c"])))
        lo, hi = thermal.range_c
        click.echo(
            f"temperature model applied ({lo:.1f} to {hi:.1f} degC); "
            f"{outside} station(s) outside it (warn: temp_range)"
        )
    click.echo(
        f"{len(qc)} stations: {counts['pass']} pass, {counts['warn']} warn, "
        f"{counts['fail']} fail; wrote {out_file} ({len(result)} columns)"
    )


@main.command()
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("out/demo"),
    show_default=True,
    help="Working folder (cleared first if an earlier demo made it).",
)
@click.option("--seed", type=int, default=7, show_default=True, help="Random seed.")
@click.option(
    "--speed",
    type=click.FloatRange(min=1.0),
    default=500.0,
    show_default=True,
    help="Virtual seconds per real second during the run.",
)
@fail_cleanly
def demo(out_dir: Path, seed: int, speed: float) -> None:
    """The main job on the virtual instrument: a four-hour survey of a 3000 m geothermal
    well through the real firmware in its simulator, downloaded, merged, processed and
    compared with the truth."""
    from .demo import run_demo

    run_demo(out_dir, seed, echo=click.echo, speed=speed)


@main.group()
def plan() -> None:
    """Plan before the work: chamber steps for a calibration, a run's heat and energy."""


def _register_commands() -> None:
    """Attach the sub-commands that live in ``boretrace.commands`` modules: ``COMMANDS``
    at the top level, ``SIMULATE_COMMANDS`` under ``simulate`` (alias ``sim``),
    ``PLAN_COMMANDS`` under ``plan``."""
    import importlib
    import pkgutil

    from . import commands

    for info in pkgutil.iter_modules(commands.__path__):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        for command in getattr(module, "COMMANDS", ()):
            main.add_command(command)
        for command in getattr(module, "SIMULATE_COMMANDS", ()):
            simulate.add_command(command)
        for command in getattr(module, "PLAN_COMMANDS", ()):
            plan.add_command(command)


_register_commands()
main.add_command(simulate, name="sim")  # `boretrace sim module …` reads as the issue writes it
