"""Speed and peak memory of the trajectory kernels against welleng and wellpathpy.

One run, the same synthetic wells for everyone (random walk in inclination and
azimuth, 10–50 m between stations):

  minimum curvature   1e4 and 1e6 stations: boretrace ``trajectory.methods.positions``,
                      welleng ``utils.MinCurve`` (its kernel; ``Survey`` adds more on top),
                      wellpathpy ``mincurve.minimum_curvature``; target boretrace ≤ wellpathpy
  arc interpolation   a 1 m MD grid over 1e5 stations (about 3e6 points):
                      boretrace ``interpolate.at_md`` (positions + inc/azi) and
                      ``position_at_md``; welleng ``MinCurve.interpolate`` (its vectorised
                      fast path, with and without angles) and ``Survey.interpolate_mds``
                      (its survey-level call); wellpathpy ``minimum_curvature.resample``
                      (positions only, a Python loop over intervals that masks every
                      query: O(stations × points), so it is measured on 1e4 stations and
                      boretrace is timed again at that size). Target: ≥ 10× the faster peer.

Times are the best of several interleaved repeats (wall clock, ``time.perf_counter``);
peak memory is the tracemalloc peak of one further call. Run by hand,
``python bench/trajectory.py`` (one to two minutes); nothing here is asserted.
"""

from __future__ import annotations

import time
import tracemalloc
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import wellpathpy as wp
from welleng.survey import Survey as WellengSurvey
from welleng.utils import MinCurve

from boretrace.trajectory.interpolate import arcs, at_md, position_at_md
from boretrace.trajectory.methods import positions


def synthetic_well(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """MD, inclination, azimuth of a random but drillable well with ``n`` stations."""
    rng = np.random.default_rng(seed)
    md = np.concatenate([[0.0], np.cumsum(rng.uniform(10, 50, n - 1))])
    inc = np.clip(5 + np.cumsum(rng.normal(0, 1, n)), 1.0, 170.0)
    azi = np.cumsum(rng.normal(0, 2, n)) % 360.0
    return md, inc, azi


def peak_mib(func: Callable[[], Any]) -> float:
    """The tracemalloc peak of one call, MiB."""
    tracemalloc.start()
    func()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak / 2**20


def report(title: str, cases: list[tuple[str, Callable[[], Any]]], repeats: int) -> list[float]:
    """Time the cases in interleaved rounds (best of ``repeats`` each, so a busy moment of
    the machine hits all alike), print times, peaks and ratios to the last; return times."""
    best = [np.inf] * len(cases)
    for _ in range(repeats):
        for k, (_, func) in enumerate(cases):
            start = time.perf_counter()
            func()
            best[k] = min(best[k], time.perf_counter() - start)
    ref_name, ref = cases[-1][0], best[-1]
    print(f"\n{title}")
    print(f"  {'':56s} {'time':>10s} {'peak MiB':>9s}  ÷ {ref_name}")
    for (name, func), t in zip(cases, best, strict=True):
        print(f"  {name:56s} {t * 1e3:8.1f}ms {peak_mib(func):9.1f}  {t / ref:7.3f}")
    return best


def bench_minimum_curvature(n: int, repeats: int) -> None:
    """The kernel on one well of ``n`` stations, compared with wellpathpy."""
    md, inc, azi = synthetic_well(n)
    inc_r, azi_r = np.radians(inc), np.radians(azi)
    diff = np.abs(positions(md, inc, azi) - MinCurve(md, inc_r, azi_r, frame="nev").poss).max()
    cases = [
        ("boretrace positions (minimum curvature)", lambda: positions(md, inc, azi)),
        ("welleng MinCurve(frame='nev')", lambda: MinCurve(md, inc_r, azi_r, frame="nev")),
        (
            "wellpathpy mincurve.minimum_curvature",
            lambda: wp.mincurve.minimum_curvature(md, inc, azi),
        ),
    ]
    title = f"minimum curvature, {n:.0e} stations (max |Δ| to welleng {diff:.1e} m)"
    report(title, cases, repeats)


def bench_interpolation(n: int, repeats: int) -> None:
    """A 1 m grid over ``n`` stations, compared with welleng's vectorised fast path."""
    md, inc, azi = synthetic_well(n, seed=1)
    grid = np.arange(0.0, md[-1], 1.0)
    inc_r, azi_r = np.radians(inc), np.radians(azi)
    ours = arcs(md, inc, azi)
    mc = MinCurve(md, inc_r, azi_r, frame="nev")
    mc.interpolate(grid[:2])  # let welleng build its caches outside the timing
    pos, qi, _ = at_md(ours, grid)
    wpos, winc, _ = mc.interpolate(grid, angles=True)
    title = (
        f"arc interpolation, 1 m grid over {n:.0e} stations = {grid.size:.2e} points "
        f"(max |Δ| to welleng {np.abs(pos - wpos).max():.1e} m, "
        f"{np.abs(qi - np.degrees(winc)).max():.1e} deg)"
    )
    cases = [
        ("boretrace position_at_md, arcs prepared", lambda: position_at_md(ours, grid)),
        ("welleng MinCurve.interpolate (positions), prepared", lambda: mc.interpolate(grid)),
        ("boretrace arcs() + at_md (pos + inc/azi)", lambda: at_md(arcs(md, inc, azi), grid)),
        ("welleng MinCurve(...) + .interpolate(angles=True)",
         lambda: MinCurve(md, inc_r, azi_r, frame="nev").interpolate(grid, angles=True)),
        ("boretrace at_md (pos + inc/azi), arcs prepared", lambda: at_md(ours, grid)),
        ("welleng MinCurve.interpolate(angles=True), prepared",
         lambda: mc.interpolate(grid, angles=True)),
    ]  # fmt: skip
    times = report(title, cases, repeats)
    print(
        f"  positions only: welleng / boretrace = {times[1] / times[0]:.1f}x; with angles and "
        f"set-up: {times[3] / times[2]:.1f}x; with angles, prepared: {times[5] / times[4]:.1f}x"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        survey = WellengSurvey(md=md, inc=inc, azi=azi, error_model=None)
        cases = [
            ("boretrace at_md (pos + inc/azi), arcs prepared", lambda: at_md(ours, grid)),
            ("welleng Survey.interpolate_mds (survey level)", lambda: survey.interpolate_mds(grid)),
        ]
        report("the same with welleng's survey-level call (one repeat)", cases, 1)


def bench_wellpathpy_resample(n: int) -> None:
    """wellpathpy's resample is O(stations × points): a smaller well, positions only."""
    md, inc, azi = synthetic_well(n, seed=2)
    grid = np.arange(0.0, md[-1], 1.0)
    log = wp.deviation(md, inc, azi).minimum_curvature()
    ours = arcs(md, inc, azi)
    theirs = log.resample(grid)
    diff = np.abs(
        position_at_md(ours, grid)
        - np.column_stack([theirs.northing, theirs.easting, theirs.depth])
    ).max()
    title = (
        f"arc interpolation (positions), 1 m grid over {n:.0e} stations = {grid.size:.2e} "
        f"points (max |Δ| to wellpathpy {diff:.1e} m; one repeat)"
    )
    cases = [
        ("boretrace position_at_md, arcs prepared", lambda: position_at_md(ours, grid)),
        ("wellpathpy minimum_curvature.resample", lambda: log.resample(grid)),
    ]
    report(title, cases, 1)


def main() -> None:
    """Run every benchmark once and print the tables."""
    start = time.perf_counter()
    bench_minimum_curvature(10_000, repeats=50)
    bench_minimum_curvature(1_000_000, repeats=3)
    bench_interpolation(100_000, repeats=7)
    bench_wellpathpy_resample(10_000)
    print(f"\ntotal {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
