"""Pieces shared by every command: clean failure on bad input, site and output options."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import click

from ..earth import Site
from ..errors import InputError


def fail_cleanly(func: Callable[..., Any]) -> Callable[..., Any]:
    """Turn InputError into one clear line and exit status 2."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except InputError as exc:
            click.echo(f"error: {exc}", err=True)
            sys.exit(2)

    return wrapper


def make_site(latitude: float, height: float, gravity: float | None) -> Site:
    """A Site from CLI options; an impossible value is an InputError naming the option."""
    try:
        return Site(latitude, height, gravity)
    except ValueError as exc:
        text = str(exc)
        option = (
            "--latitude" if "latitude" in text else "--height" if "height" in text else "--gravity"
        )
        raise InputError(text, option) from None


def parse_pair(
    text: str, option: str, valid: Callable[[float, float], bool], expected: str
) -> tuple[float, float]:
    """Two comma-separated numbers from an option, or an InputError naming it."""
    try:
        a, b = (float(x) for x in text.split(","))
    except ValueError:
        raise InputError(f"expected {expected}, got {text!r}", option) from None
    if not valid(a, b):
        raise InputError(f"expected {expected}, got {text!r}", option)
    return a, b


def site_options(func: Callable[..., Any]) -> Callable[..., Any]:
    """--latitude, --height and --gravity, shared by every command that needs the site."""
    func = click.option(
        "--gravity",
        type=float,
        default=None,
        help="Measured local gravity, m/s² (default: WGS84 normal gravity).",
    )(func)
    func = click.option(
        "--height",
        type=float,
        default=0.0,
        show_default=True,
        help="Site height above the ellipsoid, m.",
    )(func)
    func = click.option(
        "--latitude", type=float, required=True, help="Site latitude, degrees (north positive)."
    )(func)
    return func


out_dir_option = click.option(
    "-o",
    "--out",
    "out_dir",
    type=click.Path(file_okay=False, path_type=Path),
    required=True,
    help="Output folder.",
)


def out_file_option(help_text: str) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """``-o/--out FILE``, required, with the command's own description of the file."""
    return click.option(
        "-o",
        "--out",
        "out_file",
        type=click.Path(dir_okay=False, path_type=Path),
        required=True,
        help=help_text,
    )


quiet_noise_option = click.option(
    "--quiet-noise", is_flag=True, help="White noise only (no bias instability)."
)
