"""Pass / warn / fail rules: one small type shared by calibration and survey QC."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

PASS, WARN, FAIL = "pass", "warn", "fail"
_RANK = {PASS: 0, WARN: 1, FAIL: 2}


@dataclass(frozen=True)
class Limit:
    """A rule on |value|: warn above ``warn``, fail above ``fail``, in ``unit``."""

    name: str
    warn: float
    fail: float
    unit: str
    meaning: str


@dataclass(frozen=True)
class Check:
    """One rule evaluated: the worst |value| seen, where, and the verdict."""

    limit: Limit
    value: float
    where: str
    status: str

    def to_dict(self) -> dict[str, object]:
        return {
            "rule": self.limit.name,
            "status": self.status,
            "value": self.value,
            "unit": self.limit.unit,
            "warn_above": self.limit.warn,
            "fail_above": self.limit.fail,
            "where": self.where,
            "meaning": self.limit.meaning,
        }


def grade(values: ArrayLike, warn: ArrayLike, fail: ArrayLike) -> NDArray:
    """Element-wise verdict of |values| against thresholds (object array of pass/warn/fail)."""
    v = np.abs(np.asarray(values, dtype=float))
    return np.where(v > fail, FAIL, np.where(v > warn, WARN, PASS)).astype(object)


def check(values: ArrayLike, limit: Limit, labels: list[str]) -> Check:
    """Evaluate a rule over several values; report the worst one and its label."""
    v = np.abs(np.asarray(values, dtype=float)).ravel()
    k = int(np.argmax(v))
    return Check(limit, float(v[k]), labels[k], str(grade(v[k], limit.warn, limit.fail)))


def worst(statuses: list[str]) -> str:
    """The worst of several verdicts."""
    return max(statuses, key=_RANK.__getitem__, default=PASS)
