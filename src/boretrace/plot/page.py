"""The HTML page of a trajectory: metadata, a summary table and the figures beside it.

Self-contained apart from the PNGs in the same folder: inline CSS, no scripts, no
remote fonts or CDN, so it opens from a USB stick on a rig without internet.
"""

from __future__ import annotations

import html

import numpy as np

from ..export.listing import Listing
from ..export.metadata import Identity, header_items
from .covariance import Ellipses

STYLE = """
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1100px; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; }
td, th { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; }
td.num { text-align: right; font-family: monospace; }
figure { margin: 1em 0; }
img { max-width: 100%; border: 1px solid #ddd; }
figcaption { color: #555; font-size: 0.9em; }
"""


def summary_rows(listing: Listing, ellipses: Ellipses | None) -> list[tuple[str, str]]:
    """The numbers people ask for first: extent, TD position, maxima, closure, uncertainty."""
    u = listing.unit
    md, inc, dls = listing["md"], listing["inc"], listing["dls"]
    k_dls = int(np.argmax(dls))
    north, east = listing["north"][-1], listing["east"][-1]
    closure = float(np.hypot(north, east))
    closure_azi = float(np.degrees(np.arctan2(east, north)) % 360.0)
    rows = [
        ("Stations", f"{len(listing)}"),
        ("MD range", f"{md[0]:.2f} – {md[-1]:.2f} {u}"),
        ("TVD at last station", f"{listing['tvd'][-1]:.2f} {u}"),
        ("North, east at last station", f"{north:.2f} {u}, {east:.2f} {u}"),
        ("Closure at last station", f"{closure:.2f} {u} towards {closure_azi:.2f} deg"),
        ("Vertical section at last station", f"{listing['vs'][-1]:.2f} {u}"),
        ("Maximum inclination", f"{inc.max():.2f} deg at MD {md[int(np.argmax(inc))]:.2f} {u}"),
        ("Maximum DLS", f"{dls[k_dls]:.2f} {listing.field('dls').unit} at MD {md[k_dls]:.2f} {u}"),
    ]
    if ellipses is not None:
        conf = f"{100 * ellipses.confidence:g} %"
        rows.append(
            (
                f"Horizontal ellipse at MD {ellipses.md_m[-1] / listing.to_m:.2f} {u} ({conf})",
                f"{ellipses.semi_major_m[-1]:.2f} × {ellipses.semi_minor_m[-1]:.2f} m, "
                f"major axis {ellipses.major_azi_deg[-1]:.1f} deg",
            )
        )
    return rows


def _table(rows: list[tuple[str, str]], numeric: bool = False) -> str:
    cls = ' class="num"' if numeric else ""
    body = "\n".join(
        f"<tr><th>{html.escape(a)}</th><td{cls}>{html.escape(b)}</td></tr>" for a, b in rows
    )
    return f"<table>\n{body}\n</table>"


def page_head(title: str) -> str:
    """The start of a self-contained page: doctype, head with the inline style, the title."""
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{html.escape(title)}</title>
<style>{STYLE}</style>
</head>
<body>
<h1>{html.escape(title)}</h1>"""


def figures_html(figures: list[tuple[str, str]]) -> str:
    """One <figure> per (PNG file name, caption), files beside the page."""
    return "\n".join(
        f'<figure><img src="{html.escape(name)}" alt="{html.escape(caption)}">'
        f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        for name, caption in figures
    )


def render_page(
    listing: Listing,
    ident: Identity,
    figures: list[tuple[str, str]],
    ellipses: Ellipses | None,
) -> str:
    """index.html text; ``figures`` holds (file name, caption) of PNGs in the same folder."""
    title = f"{ident.well} / {ident.wellbore}: trajectory"
    figs = figures_html(figures)
    return f"""{page_head(title)}
<h2>Summary</h2>
{_table(summary_rows(listing, ellipses), numeric=True)}
<h2>Metadata</h2>
{_table(header_items(listing, ident))}
<h2>Figures</h2>
{figs}
</body>
</html>
"""
