"""Plots of a trajectory listing (PNG, Agg backend) and the local HTML page showing them.

:func:`write_plots` draws every figure before it writes any file, so bad input leaves
nothing behind; every file is written atomically.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from ..export.listing import Listing
from ..export.metadata import Identity
from ..fileio import atomic_open, write_text
from . import figures
from .covariance import Ellipses
from .page import render_page

DPI = 110


def draw_all(
    listing: Listing, ellipses: Ellipses | None, every: int | None, scale: float
) -> list[tuple[str, str, Figure]]:
    """(file name, caption, figure) of every plot, in page order."""
    plan_caption = "Plan view: north against east, equal scales"
    if ellipses is not None:
        plan_caption += f", with {100 * ellipses.confidence:g} % horizontal error ellipses"
        plan_caption += f" drawn {scale:g}× enlarged" if scale != 1.0 else " to scale"
    out = [
        ("plan.png", plan_caption, figures.plan_view(listing, ellipses, every, scale)),
        (
            "section.png",
            "Vertical section: TVD down against the vertical section",
            figures.vertical_section(listing),
        ),
        ("view3d.png", "3-D view (TVD down)", figures.view_3d(listing)),
        (
            "profiles.png",
            "Inclination, azimuth and dogleg severity against MD",
            figures.profiles(listing),
        ),
    ]
    if ellipses is not None:
        out.append(
            (
                "uncertainty.png",
                "Horizontal ellipse semi-axes and vertical σ against MD",
                figures.uncertainty_profile(listing, ellipses),
            )
        )
    return out


def save_png(fig: Figure, path: Path) -> None:
    """Save a figure as PNG atomically and free it."""
    with atomic_open(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=DPI)
    plt.close(fig)


def write_plots(
    out_dir: Path,
    listing: Listing,
    ident: Identity,
    ellipses: Ellipses | None = None,
    every: int | None = None,
    scale: float = 1.0,
) -> list[Path]:
    """Write the PNGs and index.html into ``out_dir``; return the paths written."""
    drawn = draw_all(listing, ellipses, every, scale)
    written = []
    for name, _, fig in drawn:
        save_png(fig, out_dir / name)
        written.append(out_dir / name)
    page = out_dir / "index.html"
    write_text(page, render_page(listing, ident, [(n, c) for n, c, _ in drawn], ellipses))
    return [*written, page]
