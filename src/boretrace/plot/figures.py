"""The trajectory figures: plan view, vertical section, 3-D view, profiles against MD and
the uncertainty along the hole. Each function returns a matplotlib Figure (Agg backend).

Axis labels carry the unit and, for horizontal positions and azimuths, the north
reference, so a figure read on its own cannot be taken for the wrong frame.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from ..export.listing import Listing
from ..export.metadata import NORTH_WORDS
from .covariance import Ellipses

LINE = {"color": "tab:blue", "lw": 1.6}
ELLIPSE = {"color": "tab:red", "lw": 0.9}


def north_label(listing: Listing) -> str:
    """What "north" means here, for axis labels: true, grid (with CRS), or unknown."""
    ref = listing.meta.north_reference
    if ref == "grid" and listing.meta.crs:
        return f"grid north, {listing.meta.crs}"
    return NORTH_WORDS[ref] if ref != "unknown" else "north reference unknown"


def ellipse_points(
    east: float, north: float, a: float, b: float, azi_deg: float, n: int = 73
) -> tuple[NDArray, NDArray]:
    """East and north of an ellipse: semi-axes a (along ``azi_deg`` from north) and b."""
    t = np.linspace(0.0, 2.0 * np.pi, n)
    az = np.radians(azi_deg)
    major = np.array([np.sin(az), np.cos(az)])  # (east, north) of the major axis
    minor = np.array([np.cos(az), -np.sin(az)])
    pts = a * np.cos(t)[:, None] * major + b * np.sin(t)[:, None] * minor
    return east + pts[:, 0], north + pts[:, 1]


def every_nth(count: int, every: int | None, most: int = 25) -> NDArray:
    """Indices 0, N, 2N, … and the last one; N = ``every`` or chosen for at most ``most``.

    A regular index closer than N/2 to the last one gives way to it, so no two ellipses
    crowd the end of the hole.
    """
    step = every or max(1, int(np.ceil(count / most)))
    picks = np.arange(0, count, step)
    if picks.size > 1 and count - 1 - picks[-1] < step / 2:
        picks = picks[:-1]
    return np.unique(np.r_[picks, count - 1])


def break_wraps(x: NDArray, azi_deg: NDArray) -> tuple[NDArray, NDArray]:
    """Insert a gap (NaN) where the azimuth wraps through 0/360, so no line crosses the plot."""
    wraps = np.flatnonzero(np.abs(np.diff(azi_deg)) > 180.0) + 1
    return np.insert(x.astype(float), wraps, np.nan), np.insert(
        azi_deg.astype(float), wraps, np.nan
    )


def _mark_ends(ax: plt.Axes, x: NDArray, y: NDArray) -> None:
    ax.plot(x[0], y[0], "o", color="tab:green", ms=6, label="first station")
    ax.plot(x[-1], y[-1], "s", color="k", ms=6, label="last station")


def plan_view(
    listing: Listing, ellipses: Ellipses | None = None, every: int | None = None, scale: float = 1.0
) -> Figure:
    """North against east, equal axes; the horizontal error ellipses when given."""
    u = listing.unit
    east, north = listing["east"], listing["north"]
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    ax.plot(east, north, **LINE, label="trajectory")
    _mark_ends(ax, east, north)
    if ellipses is not None:
        for n, k in enumerate(every_nth(len(ellipses), every)):
            s = ellipses.station[k]
            e_pts, n_pts = ellipse_points(
                east[s],
                north[s],
                scale * ellipses.semi_major_m[k] / listing.to_m,
                scale * ellipses.semi_minor_m[k] / listing.to_m,
                ellipses.major_azi_deg[k],
            )
            label = None
            if n == 0:
                label = f"{100 * ellipses.confidence:g} % ellipse"
                label += f" (x{scale:g})" if scale != 1.0 else ""
            ax.plot(e_pts, n_pts, **ELLIPSE, label=label)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"East ({u})")
    ax.set_ylabel(f"North ({u}, {north_label(listing)})")
    ax.set_title("Plan view")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def vertical_section(listing: Listing) -> Figure:
    """TVD (down) against vertical section, equal axes."""
    u = listing.unit
    vs, tvd = listing["vs"], listing["tvd"]
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    ax.plot(vs, tvd, **LINE, label="trajectory")
    _mark_ends(ax, vs, tvd)
    ax.set_aspect("equal", adjustable="datalim")
    ax.invert_yaxis()
    azimuth = listing.meta.vs_azimuth_deg
    along = "azimuth unknown" if azimuth is None else f"along {azimuth:.2f} deg"
    ax.set_xlabel(f"Vertical section ({u}, {along}, {north_label(listing)})")
    ax.set_ylabel(f"TVD ({u}, down)")
    ax.set_title("Vertical section")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def view_3d(listing: Listing) -> Figure:
    """The trajectory in 3-D: east, north, TVD down, equal scales."""
    u = listing.unit
    east, north, tvd = listing["east"], listing["north"], listing["tvd"]
    fig = plt.figure(figsize=(7.5, 7.5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(east, north, tvd, **LINE, label="trajectory")
    ax.plot(east, north, np.full_like(tvd, tvd.max()), color="0.6", lw=0.8, label="plan shadow")
    ax.scatter([east[0]], [north[0]], [tvd[0]], color="tab:green", s=25, label="first station")
    ax.scatter(
        [east[-1]], [north[-1]], [tvd[-1]], color="k", marker="s", s=25, label="last station"
    )
    ax.set_aspect("equal")
    ax.invert_zaxis()
    ax.set_xlabel(f"East ({u})")
    ax.set_ylabel(f"North ({u}, {north_label(listing)})")
    ax.set_zlabel(f"TVD ({u}, down)")
    ax.set_title("3-D view")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return fig


def profiles(listing: Listing) -> Figure:
    """Inclination, azimuth and dogleg severity against MD."""
    md = listing["md"]
    fig, axes = plt.subplots(3, 1, figsize=(8.5, 8), sharex=True)
    rows = (
        ("inc", "Inclination (deg)"),
        ("azi", f"Azimuth (deg, {north_label(listing)})"),
        ("dls", f"DLS ({listing.field('dls').unit})"),
    )
    for ax, (role, label) in zip(axes, rows, strict=True):
        x, y = (md, listing[role]) if role != "azi" else break_wraps(md, listing[role])
        ax.plot(x, y, ".-", **LINE, ms=3)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[1].set_ylim(0, 360)
    axes[1].set_yticks(range(0, 361, 90))
    axes[-1].set_xlabel(f"MD ({listing.unit})")
    fig.suptitle("Inclination, azimuth and dogleg severity")
    fig.tight_layout()
    return fig


def uncertainty_profile(listing: Listing, ellipses: Ellipses) -> Figure:
    """Semi-axes of the horizontal ellipse (and vertical σ) against MD, in metres."""
    md = listing["md"][ellipses.station]
    fig, ax = plt.subplots(figsize=(8.5, 4.5))
    conf = f"{100 * ellipses.confidence:g} %"
    ax.plot(md, ellipses.semi_major_m, ".-", color="tab:red", label=f"semi-major ({conf})")
    ax.plot(md, ellipses.semi_minor_m, ".-", color="tab:orange", label=f"semi-minor ({conf})")
    if ellipses.sigma_vertical_m is not None:
        ax.plot(md, ellipses.sigma_vertical_m, ".-", color="tab:purple", label="vertical 1σ")
    ax.set_xlabel(f"MD ({listing.unit})")
    ax.set_ylabel("Position uncertainty (m)")
    ax.set_title("Position uncertainty along the hole")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    return fig
