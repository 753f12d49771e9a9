"""The run report: an HTML page with the QA sections (job.qa_report), the trajectory
figures, the station/QC table, the in/out comparison and the temperature log, and the
PNGs it shows.

The trajectory figures and summary are :mod:`boretrace.plot`'s own; this adds what only
a job has: every record with its flags, both legs, and the temperatures against depth.
Like the plot page it is self-contained (inline CSS, no scripts) apart from the PNGs.
Printed (print CSS, A4 portrait, 12 mm margins) every section starts a new page, wide
tables shrink to the page's width, and rows and figures are not split across pages.
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from ..clearance.run import Scan, summary_lines
from ..export.listing import Listing
from ..export.metadata import Identity, header_items
from ..fileio import write_text
from ..planning import GradientFit
from ..plot import draw_all, save_png
from ..plot.clearance import draw_clearance
from ..plot.covariance import Ellipses
from ..plot.page import STYLE, figures_html, summary_rows
from .inout import Comparison
from .qa_report import Section

TemperatureLog = tuple[np.ndarray, GradientFit | None]
"""Every record's TVD (NaN where none) and the gradient fit of the used stations."""
GRADIENT_COLUMNS = (
    ("top_tvd_m", "Top TVD (m)", "{:.1f}"),
    ("bottom_tvd_m", "Bottom TVD (m)", "{:.1f}"),
    ("top_temp_c", "T top (degC)", "{:.2f}"),
    ("bottom_temp_c", "T bottom (degC)", "{:.2f}"),
    ("gradient_c_per_km", "Gradient (degC/km)", "{:.2f}"),
    ("sigma_c_per_km", "σ (degC/km)", "{:.2f}"),
    ("points", "Stations", "{:d}"),
)

CLEARANCE_COLUMNS = (
    ("offset", "Offset", "{}"),
    ("min_sf", "Minimum SF", "{:.3f}"),
    ("ref_md_m", "at MD (m)", "{:.1f}"),
    ("offset_md_m", "Offset MD (m)", "{:.1f}"),
    ("ctc_m", "Centre to centre (m)", "{:.2f}"),
    ("below_warn", "Stations below warning", "{:d}"),
    ("below_stop", "Stations below stop", "{:d}"),
)
STATION_COLUMNS = (
    ("seq", "Record", "{:d}"),
    ("time", "Time (UTC, corrected)", "{}"),
    ("md_m", "MD (m)", "{:.2f}"),
    ("leg", "Leg", "{}"),
    ("inc_deg", "Inc (deg)", "{:.3f}"),
    ("azi_deg", "Azi (deg)", "{:.3f}"),
    ("gtf_deg", "GTF (deg)", "{:.2f}"),
    ("d_inc_deg", "ΔInc vs module (deg)", "{:+.4f}"),
    ("d_azi_deg", "ΔAzi vs module (deg)", "{:+.4f}"),
    ("module_temp_c", "T module (degC)", "{:.2f}"),
    ("borehole_temp_c", "T borehole (degC)", "{:.2f}"),
    ("qc", "QC", "{}"),
    ("flags", "Flags", "{}"),
    ("used", "Used", "{}"),
)
PAIR_COLUMNS = (
    ("record_in", "Record in", "{:d}"),
    ("record_out", "Record out", "{:d}"),
    ("md_in_m", "MD in (m)", "{:.2f}"),
    ("md_out_m", "MD out (m)", "{:.2f}"),
    ("d_inc_deg", "ΔInc (deg)", "{:+.3f}"),
    ("inc_tol_deg", "tol (deg)", "{:.2f}"),
    ("d_azi_deg", "ΔAzi (deg)", "{:+.3f}"),
    ("azi_tol_deg", "tol (deg)", "{:.2f}"),
    ("azi_compared", "Azi compared", "{}"),
    ("result", "Result", "{}"),
)


PRINT_STYLE = """
section.page { margin-bottom: 2em; }
table.wide { font-size: 0.8em; }
.warning { color: #a00; font-weight: bold; }
@page { size: A4 portrait; margin: 12mm; }
@media print {
  body { max-width: none; margin: 0; font-size: 9pt; }
  section.page { break-before: page; margin: 0; }
  section.page:first-of-type { break-before: auto; }
  table { width: 100%; table-layout: fixed; }
  table.wide { font-size: 5.5pt; }
  td, th { padding: 0.1em 0.25em; overflow-wrap: anywhere; word-break: break-word; }
  tr, figure, img { break-inside: avoid; }
  img { box-sizing: border-box; max-height: 235mm; width: auto; max-width: 100%; }
}
"""


def report_head(title: str) -> str:
    """The start of the report page: the plot page's style plus the print rules."""
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{html.escape(title)}</title>
<style>{STYLE}{PRINT_STYLE}</style>
</head>
<body>"""


def section_html(key: str, title: str, body: str) -> str:
    """One page of the report."""
    return f'<section class="page" id="{key}">\n<h2>{html.escape(title)}</h2>\n{body}\n</section>'


def _cell(value: Any, fmt: str) -> str:
    if value is None or value == "" or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, np.integer):
        value = int(value)
    return fmt.format(value)


def html_table(
    columns: Mapping[str, Sequence[Any]], spec: Sequence[tuple[str, str, str]], wide: bool = False
) -> str:
    """A table of the ``spec`` columns (key, title, format) present in ``columns``."""
    present = [s for s in spec if s[0] in columns]
    head = "".join(f"<th>{html.escape(title)}</th>" for _, title, _ in present)
    n = len(columns[present[0][0]]) if present else 0
    body = "\n".join(
        "<tr>"
        + "".join(
            f'<td class="num">{html.escape(_cell(columns[key][k], fmt))}</td>'
            for key, _, fmt in present
        )
        + "</tr>"
        for k in range(n)
    )
    kind = ' class="wide"' if wide else ""
    return f"<table{kind}>\n<tr>{head}</tr>\n{body}\n</table>"


def _pairs_table(rows: Sequence[tuple[str, str]]) -> str:
    def row(a: str, b: str) -> str:
        mark = ' class="warning"' if a.lower().startswith("warning") else ""
        return f"<tr{mark}><th>{html.escape(a)}</th><td>{html.escape(b)}</td></tr>"

    body = "\n".join(row(a, b) for a, b in rows)
    return f'<table class="pairs">\n{body}\n</table>'


def temperature_figure(stations: Mapping[str, Any]) -> Figure:
    """Borehole (PT100) and module temperature against MD, both legs."""
    md = np.asarray(stations["md_m"], dtype=float)
    legs = np.asarray(stations["leg"], dtype=object)
    fig, ax = plt.subplots(figsize=(6.5, 7.5))
    for key, label, color in (
        ("borehole_temp_c", "borehole (PT100)", "tab:red"),
        ("module_temp_c", "module", "tab:blue"),
    ):
        temp = np.asarray(stations[key], dtype=float)
        for leg, marker in (("in", "v-"), ("out", "^--")):
            k = (legs == leg) & np.isfinite(md) & np.isfinite(temp)
            if k.any():
                order = np.argsort(md[k])
                ax.plot(
                    temp[k][order],
                    md[k][order],
                    marker,
                    color=color,
                    ms=4,
                    lw=1,
                    label=f"{label}, {leg}-run",
                )
    ax.invert_yaxis()
    ax.set_xlabel("Temperature (degC)")
    ax.set_ylabel("MD (m)")
    ax.set_title("Temperature log")
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def gradient_figure(stations: Mapping[str, Any], log: TemperatureLog) -> Figure:
    """Borehole and module temperature against TVD, with the piecewise-linear fit and
    each interval's geothermal gradient."""
    tvd, fit = log
    used = np.asarray(stations["used"], dtype=bool)
    fig, ax = plt.subplots(figsize=(6.5, 7.5))
    for key, label, color in (
        ("borehole_temp_c", "borehole (PT100)", "tab:red"),
        ("module_temp_c", "module", "tab:blue"),
    ):
        temp = np.asarray(stations[key], dtype=float)
        for chosen, marker, note in ((used, "o", "used"), (~used, "x", "other")):
            k = chosen & np.isfinite(tvd) & np.isfinite(temp)
            if k.any():
                ax.plot(temp[k], tvd[k], marker, color=color, ms=4, label=f"{label}, {note}")
    if fit is not None:
        ax.plot(fit.knot_temp_c, fit.knots_m, "-", color="k", lw=1.2, label="gradient fit")
        for k in range(len(fit.gradient_c_km)):
            mid_t = 0.5 * (fit.knot_temp_c[k] + fit.knot_temp_c[k + 1])
            mid_z = 0.5 * (fit.knots_m[k] + fit.knots_m[k + 1])
            ax.annotate(
                f"{fit.gradient_c_km[k]:.1f} ± {fit.sigma_c_km[k]:.1f} degC/km",
                (mid_t, mid_z),
                xytext=(8, 0),
                textcoords="offset points",
                fontsize=8,
            )
    ax.invert_yaxis()
    ax.set_xlabel("Temperature (degC)")
    ax.set_ylabel("TVD (m)")
    ax.set_title("Temperature against TVD and geothermal gradient")
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def inout_figure(comparison: Comparison) -> Figure:
    """Out-run minus in-run inclination and azimuth against MD, with the tolerances."""
    p = comparison.pairs
    md = 0.5 * (p["md_in_m"] + p["md_out_m"])
    fig, axes = plt.subplots(2, 1, figsize=(8.5, 6), sharex=True)
    axes[0].plot(md, p["d_inc_deg"], "o", color="tab:blue", ms=4)
    axes[0].plot(md, p["inc_tol_deg"], "_", color="tab:red", ms=12)
    axes[0].plot(md, -p["inc_tol_deg"], "_", color="tab:red", ms=12)
    axes[0].set_ylabel("ΔInc out − in (deg)")
    shown = p["azi_compared"]
    axes[1].plot(md[shown], p["d_azi_deg"][shown], "o", color="tab:blue", ms=4)
    axes[1].plot(md[shown], p["azi_tol_deg"][shown], "_", color="tab:red", ms=12)
    axes[1].plot(md[shown], -p["azi_tol_deg"][shown], "_", color="tab:red", ms=12)
    axes[1].set_ylabel("ΔAzi out − in (deg)")
    axes[1].set_xlabel("MD (m)")
    for ax in axes:
        ax.axhline(0.0, color="0.5", lw=0.8)
        ax.grid(alpha=0.3)
    fig.suptitle(f"In-run / out-run comparison: {comparison.status} (red: tolerance)")
    fig.tight_layout()
    return fig


def draw_report(
    listing: Listing,
    ellipses: Ellipses | None,
    stations: Mapping[str, Any],
    comparison: Comparison,
    temperature: TemperatureLog | None = None,
    clearance: Scan | None = None,
) -> list[tuple[str, str, Figure]]:
    """(file name, caption, figure) of every figure of the report, in page order."""
    drawn = draw_all(listing, ellipses, None, 1.0)
    drawn.append(
        (
            "temperature.png",
            "Borehole (PT100) and module temperature against MD",
            temperature_figure(stations),
        )
    )
    if temperature is not None:
        drawn.append(
            (
                "gradient.png",
                "Temperature against TVD with the geothermal gradient per interval",
                gradient_figure(stations, temperature),
            )
        )
    if len(comparison.pairs["result"]):
        drawn.append(
            (
                "inout.png",
                "Out-run minus in-run at matching depths, with the tolerances",
                inout_figure(comparison),
            )
        )
    if clearance is not None:
        drawn += draw_clearance(clearance)
    return drawn


def clearance_html(scan: Scan | None) -> str:
    """The report's clearance section: the rule, one row per offset, and the warnings."""
    if scan is None:
        return "<p>No offsets given (<code>boretrace process --offsets WELLS.csv</code>).</p>"
    rule = scan.rule
    head = (
        f"<p>{rule.name.upper()} rule, k {rule.k:g}, surface margin {rule.surface_margin_m:g} "
        f"m, project-ahead σ {rule.sigma_pa_m:g} m; levels {scan.levels[0]:g} (warning) and "
        f"{scan.levels[1]:g} (stop); offsets from {html.escape(scan.source)} (docs/clearance.md)."
        "</p>"
    )
    summaries = scan.summaries
    table = html_table(
        {
            "offset": [s.offset for s in summaries],
            "min_sf": [np.nan if s.min_sf is None else s.min_sf for s in summaries],
            "ref_md_m": [s.ref_md_m for s in summaries],
            "offset_md_m": [s.offset_md_m for s in summaries],
            "ctc_m": [s.ctc_m for s in summaries],
            "below_warn": [s.below_warn for s in summaries],
            "below_stop": [s.below_stop for s in summaries],
        },
        CLEARANCE_COLUMNS,
    )
    warnings = summary_lines(scan)[1]
    listed = "".join(f"<li>{html.escape(w)}</li>" for w in warnings)
    return head + "\n" + table + (f"\n<ul>{listed}</ul>" if warnings else "")


def render_report(
    title: str,
    facts: Sequence[tuple[str, str]],
    listing: Listing,
    ident: Identity,
    ellipses: Ellipses | None,
    stations: Mapping[str, Any],
    comparison: Comparison,
    figures: Sequence[tuple[str, str]],
    temperature: TemperatureLog | None = None,
    clearance: Scan | None = None,
    sections: Sequence[Section] = (),
) -> str:
    """The report page's HTML; ``figures`` are (file name, caption) of PNGs beside it;
    ``sections`` the QA pages that come first, after the listing's warnings."""
    summary = comparison.summary()
    verdict = [
        ("Result", summary["status"]),
        ("Pairs", f"{summary['pairs']} ({summary['passed']} pass, {summary['failed']} fail)"),
    ]
    fit = None if temperature is None else temperature[1]
    if fit is None:
        gradients = "<p>No gradient fit (fewer than two used stations with a PT100 reading).</p>"
    else:
        how = "automatic" if fit.automatic else "given by --intervals"
        gradients = (
            f"<p>Piecewise linear in TVD, intervals {how}, residual {fit.rms_c:.3f} degC rms."
            f"</p>\n{html_table(fit.table(), GRADIENT_COLUMNS)}"
        )
    pages = [
        *(section_html(sec.key, sec.title, _pairs_table(sec.rows)) for sec in sections),
        section_html("run", "Run", _pairs_table(facts)),
        section_html("trajectory", "Trajectory summary",
                     _pairs_table(summary_rows(listing, ellipses))),
        section_html("inout", "In-run / out-run comparison",
                     _pairs_table(verdict) + "\n" + html_table(comparison.pairs, PAIR_COLUMNS,
                                                               wide=True)),
        section_html("clearance", "Clearance against offset wells", clearance_html(clearance)),
        section_html("temperature", "Temperature log: geothermal gradient", gradients),
        section_html("stations", "Stations and quality checks",
                     html_table(stations, STATION_COLUMNS, wide=True)),
        section_html("figures", "Figures", figures_html(list(figures))),
        section_html("metadata", "Listing metadata", _pairs_table(header_items(listing, ident))),
    ]  # fmt: skip
    body = "\n".join(pages)
    warnings = "".join(
        f'<p class="warning">Warning: {html.escape(w)}</p>\n' for w in listing.meta.warnings
    )
    return f"""{report_head(title)}
<h1>{html.escape(title)}</h1>
{warnings}{body}
</body>
</html>
"""


def write_report(
    out_dir: Path,
    title: str,
    facts: Sequence[tuple[str, str]],
    listing: Listing,
    ident: Identity,
    ellipses: Ellipses | None,
    stations: Mapping[str, Any],
    comparison: Comparison,
    temperature: TemperatureLog | None = None,
    clearance: Scan | None = None,
    sections: Sequence[Section] = (),
) -> list[Path]:
    """Draw every figure, then write the PNGs and ``index.html``; return the paths."""
    drawn = draw_report(listing, ellipses, stations, comparison, temperature, clearance)
    written = []
    for name, _, fig in drawn:
        save_png(fig, out_dir / name)
        written.append(out_dir / name)
    page = out_dir / "index.html"
    captions = [(n, c) for n, c, _ in drawn]
    write_text(
        page,
        render_report(
            title,
            facts,
            listing,
            ident,
            ellipses,
            stations,
            comparison,
            captions,
            temperature,
            clearance,
            sections,
        ),
    )
    return [*written, page]
