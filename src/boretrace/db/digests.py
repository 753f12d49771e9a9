"""The digests that make tampering show: a run's stations digest (SHA-256 of its
stations as stored) and the history's hash chain (each event's SHA-256 over its fields
and the hash of the event before it).

Both are computed from what the database holds, the same on SQLite and PostgreSQL (a
double round-trips exactly through either), so ``db verify`` recomputes them from the
rows and names what no longer matches.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

GENESIS = "0" * 64
"""The ``prev_hash`` of the first event."""
STATIONS_TAG = b"boretrace-stations-1\n"
EVENT_FIELDS = ("time", "user", "db_user", "action", "subject", "key", "wellbore", "details")


def stations_sha256(md: ArrayLike, inc: ArrayLike, azi: ArrayLike) -> str:
    """SHA-256 of the stations (MD m, inclination and azimuth deg) as little-endian
    doubles, row by row (−0.0 taken as 0.0: SQLite may keep either)."""
    rows = np.column_stack([np.asarray(x, dtype="<f8").reshape(-1) for x in (md, inc, azi)]).astype(
        "<f8"
    )
    rows = rows + 0.0
    digest = hashlib.sha256(STATIONS_TAG)
    digest.update(len(rows).to_bytes(8, "little"))
    digest.update(np.ascontiguousarray(rows).tobytes())
    return digest.hexdigest()


def event_sha256(prev_hash: str, fields: dict[str, Any]) -> str:
    """SHA-256 of one event: ``prev_hash`` and the event's fields (:data:`EVENT_FIELDS`)
    as canonical JSON (sorted keys, no spaces, UTF-8)."""
    body = {k: fields.get(k) for k in EVENT_FIELDS}
    text = json.dumps([prev_hash, body], sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()
