"""``boretrace export`` (a listing to TXT, CSV, Excel, LAS, WITSML or mining tables) and
``boretrace import`` (a survey back from CSV, TXT or LAS)."""

from __future__ import annotations

from pathlib import Path

import click

from .common import NAME, ListingFile, Number, check_planned, fail_cleanly, out_file_option

EXPORT_FORMATS = ("txt", "csv", "xlsx", "las", "witsml", "mining")


COORDINATE = Number(-1e8, 1e8)
"""A projected easting or northing: within ±1e8 CRS units."""


@click.command("export")
@click.argument("listing_file", metavar="LISTING.csv", type=ListingFile())
@click.option(
    "-f",
    "--format",
    "fmt",
    type=click.Choice(EXPORT_FORMATS),
    default=None,
    help="Output format (default: from the extension of -o: .txt .csv .xlsx .las .xml).",
)
@out_file_option("Output file (mining: FILE_collar.csv and FILE_survey.csv are written).")
@click.option(
    "--well", type=NAME, default=None, help="Well name (default: meta file, else file name)."
)
@click.option("--wellbore", type=NAME, default=None, help="Wellbore name (default: the well name).")
@click.option(
    "--mining-dip-sign",
    type=click.Choice(["negative-down", "positive-down"]),
    default="negative-down",
    show_default=True,
    help="Mining dip from horizontal: inc − 90 (negative down) or 90 − inc (positive down).",
)
@click.option(
    "--collar-easting", type=COORDINATE, default=None, help="Mining collar easting (CRS unit)."
)
@click.option(
    "--collar-northing", type=COORDINATE, default=None, help="Mining collar northing (CRS unit)."
)
@click.option(
    "--collar-elevation",
    type=Number(-12000.0, 12000.0, unit="m"),
    default=None,
    help="Mining collar elevation, m (default: the meta file's datum_elevation_m).",
)
@fail_cleanly
def export(
    listing_file: Path,
    fmt: str | None,
    out_file: Path,
    well: str | None,
    wellbore: str | None,
    mining_dip_sign: str,
    collar_easting: float | None,
    collar_northing: float | None,
    collar_elevation: float | None,
) -> None:
    """Export a trajectory listing (with its LISTING.csv.meta.json) for other software.

    Every format states units, north reference, convergence, CRS and datum, tool and
    calibration where the meta file gives them ("unknown" where it does not).
    """
    from ..export import export_format, export_listing
    from ..export.listing import meta_path, read_listing
    from ..export.metadata import identity
    from ..export.mining import collar_of, mining_paths

    fmt = export_format(out_file, fmt)
    planned = {"mining": mining_paths(out_file), "csv": (out_file, meta_path(out_file))}
    check_planned(planned.get(fmt, (out_file,)))
    listing = read_listing(listing_file)
    ident = identity(listing, well, wellbore)
    collar = collar_of(listing, collar_easting, collar_northing, collar_elevation)
    written = export_listing(out_file, fmt, listing, ident, collar, mining_dip_sign)
    first = (listing["md"][0], listing["north"][0], listing["east"][0])
    if fmt == "mining" and any(abs(x) > 1e-6 for x in first):
        click.echo(
            f"note: the listing starts at MD {first[0]:g} {listing.unit}, north {first[1]:g}, "
            f"east {first[2]:g}, not at the collar; mining software extends the first survey "
            "straight up to the collar"
        )
    names = ", ".join(str(p) for p in written)
    click.echo(f"{len(listing)} stations exported as {fmt}; wrote {names}")


@click.command("import")
@click.argument("survey_file", metavar="FILE", type=click.Path(path_type=Path))
@click.option(
    "-f",
    "--format",
    "fmt",
    type=click.Choice(["csv", "txt", "las"]),
    default=None,
    help="Input format (default: from the extension).",
)
@click.option(
    "--depth-unit",
    type=click.Choice(["m", "ft"]),
    default=None,
    help="Depth unit, used only where the file does not state one.",
)
@out_file_option("Output survey.csv (md_m,inc_deg,azi_deg + gtf_deg,time,temp_c,azi_ref found).")
@fail_cleanly
def import_survey(
    survey_file: Path, fmt: str | None, depth_unit: str | None, out_file: Path
) -> None:
    """Read a survey (MD, inclination, azimuth and the optional columns) from a boretrace
    CSV, TXT or LAS export, or a third-party LAS survey (DEPT/DEPTH/MD, INC/INCL/DEVI,
    AZI/AZIM/HAZI), check it and write survey.csv in metres."""
    from ..export.importers import import_survey as read_any
    from ..export.importers import write_survey_csv

    imported = read_any(survey_file, fmt, depth_unit)
    write_survey_csv(out_file, imported)
    extras = ", ".join(imported.survey.extras) or "none"
    click.echo(
        f"{len(imported.survey)} stations, azimuths from {imported.north_reference} north, "
        f"extra columns: {extras}; wrote {out_file}"
    )


COMMANDS = [export, import_survey]
