"""Depth–time merge: each record's depth, whether the probe was still, and its flags.

A record's time is the end of its averaging window (the module replies when its average
is complete); the window is ``duration_s`` long. Tool times are corrected to true time
with the clock model first. With a depth log, the record's depth is the mean depth over
the window and the probe counts as still when the winch speed stayed within
``still_speed_m_s`` and the depth within ``still_span_m`` over the whole window. With
the manual table the depth is the table's MD of the record's sequence number.

Flags (docs/job.md) say why a record cannot be a survey station; ``retried`` and
``qc_warn`` are for information only.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime

import numpy as np
from numpy.typing import NDArray

from ..device.messages import Record
from ..errors import InputError
from ..tables import format_time
from .clock import ClockModel
from .depth import DepthLog, window_stats

EXCLUDING = (
    "surface_check",
    "no_clock",
    "no_angles",
    "no_raw",
    "no_depth",
    "outside_depth_log",
    "depth_gap",
    "moving",
    "qc_fail",
    "duplicate_depth",
)
"""Flags that keep a record out of the survey, in the order they are listed."""
INFORMATIVE = ("retried", "qc_warn")


@dataclass(frozen=True)
class MergeLimits:
    """Thresholds of the merge (docs/job.md)."""

    still_speed_m_s: float = 0.05
    still_span_m: float = 0.2
    max_gap_s: float = 30.0
    duplicate_m: float = 0.5


DEFAULT_MERGE = MergeLimits()


@dataclass(frozen=True)
class Merged:
    """Per record: corrected times, depth and motion over its window, and its flags."""

    seq: NDArray
    tool_time: NDArray  # ISO strings, '' without a clock
    time: NDArray  # corrected, ISO strings, '' without a clock
    end_s: NDArray  # corrected window end, s since 1970 (NaN without a clock)
    duration_s: NDArray
    md_m: NDArray  # NaN where there is no depth
    span_m: NDArray  # NaN with manual depths
    speed_m_s: NDArray
    flags: list[list[str]]
    depth_source: str


def _flag(flags: list[list[str]], where: NDArray, name: str) -> None:
    for k in np.flatnonzero(where):
        if name not in flags[k]:
            flags[k].append(name)


def _status(records: Sequence[Record], bit: int) -> NDArray:
    return np.array([bool(r.status & bit) for r in records])


def merge_depths(
    records: Sequence[Record],
    clock: ClockModel,
    depth: DepthLog | dict[int, float],
    limits: MergeLimits = DEFAULT_MERGE,
    manual_source: str = "manual.csv",
) -> Merged:
    """Depth and stillness of every record from a depth log or the manual table."""
    n = len(records)
    seq = np.array([r.seq for r in records])
    clocked = _status(records, 0x08)
    tool_s = np.array([float(r.time) for r in records])
    end = np.where(clocked, clock.to_true(tool_s), np.nan)
    duration = np.array([float(r.duration_s) for r in records])
    flags: list[list[str]] = [[] for _ in range(n)]
    _flag(flags, _status(records, 0x10), "surface_check")
    _flag(flags, ~clocked, "no_clock")
    _flag(flags, ~_status(records, 0x01), "no_angles")
    _flag(flags, ~_status(records, 0x02), "no_raw")
    _flag(flags, _status(records, 0x20), "retried")
    span = speed = np.full(n, np.nan)
    if isinstance(depth, DepthLog):
        md, span, speed = _from_log(
            depth, end, duration * clock.rate, clocked, records, flags, limits
        )
        source = depth.source
    else:
        md = np.array([depth.get(int(s), np.nan) for s in seq])
        _flag(flags, ~np.isfinite(md), "no_depth")
        source = manual_source
    times = [format_time(r.timestamp) if ok else "" for r, ok in zip(records, clocked, strict=True)]
    corrected = [format_time(_utc(t)) if ok else "" for t, ok in zip(end, clocked, strict=True)]
    return Merged(
        seq,
        np.array(times, dtype=object),
        np.array(corrected, dtype=object),
        end,
        duration,
        md,
        span,
        speed,
        flags,
        source,
    )


def _utc(seconds: float) -> datetime:
    return datetime.fromtimestamp(float(seconds), UTC)


def _from_log(
    log: DepthLog,
    end: NDArray,
    width: NDArray,
    clocked: NDArray,
    records: Sequence[Record],
    flags: list[list[str]],
    limits: MergeLimits,
) -> tuple[NDArray, NDArray, NDArray]:
    """Depth, depth span and speed over each window; flags; refuses a log that misses the run."""
    end0 = np.where(clocked, end, log.time_s[0])
    stats = window_stats(log, end0 - width, end0)
    inside = stats.inside & clocked
    downhole = clocked & ~_status(records, 0x10)
    if downhole.any() and not inside[downhole].any():
        first, last = np.nanmin(end[downhole] - width[downhole]), np.nanmax(end[downhole])
        lo, hi = log.span
        raise InputError(
            f"the depth log covers {format_time(_utc(lo))} to {format_time(_utc(hi))} but the "
            f"tool measured from {format_time(_utc(first))} to {format_time(_utc(last))} "
            "(clock-corrected): it does not cover the run (another run's log, or wrong clock "
            "checks?)",
            log.source,
            field="time",
        )
    _flag(flags, clocked & ~inside, "outside_depth_log")
    _flag(flags, inside & (stats.gap_s > limits.max_gap_s), "depth_gap")
    moving = (stats.speed_m_s > limits.still_speed_m_s) | (stats.span_m > limits.still_span_m)
    _flag(flags, inside & moving, "moving")
    md = np.where(inside, stats.depth_m, np.nan)
    return md, np.where(inside, stats.span_m, np.nan), np.where(inside, stats.speed_m_s, np.nan)


def assign_legs(md_m: NDArray, end_s: NDArray, basis: NDArray) -> NDArray:
    """``in`` up to and including the deepest ``basis`` record (the turn, in time),
    ``out`` after it, ``''`` where there is no depth. ``basis`` are the records trusted to
    say where the bottom was (the good ones); all records with a depth when there are none.
    """
    have = np.isfinite(md_m)
    legs = np.full(len(md_m), "", dtype=object)
    ref = np.flatnonzero(basis & have) if np.any(basis & have) else np.flatnonzero(have)
    if not ref.size:
        return legs
    ref = ref[np.argsort(end_s[ref], kind="stable")]
    turn = end_s[ref[int(np.argmax(md_m[ref]))]]
    legs[have] = np.where(end_s[have] <= turn, "in", "out")
    return legs


def duplicate_depths(
    md_m: NDArray, end_s: NDArray, legs: NDArray, good: NDArray, tol_m: float
) -> NDArray:
    """Good records within ``tol_m`` of an earlier good record of the same leg."""
    idx = np.flatnonzero(good)
    md, t, leg = md_m[idx], end_s[idx], legs[idx]
    close = np.abs(md[:, None] - md[None, :]) < tol_m
    earlier = t[None, :] < t[:, None]
    same = leg[:, None] == leg[None, :]
    dup = np.zeros(len(md_m), dtype=bool)
    dup[idx] = np.any(close & earlier & same, axis=1)
    return dup
