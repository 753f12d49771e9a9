"""The job's audit log: one JSON object per line, appended, never rewritten.

Every job command records when it ran, what it read (with each file's SHA-256), what it
wrote and which software did it, so a result can be traced back to the bytes it came
from and a re-run can be recognised as one.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable, Mapping
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from .. import __version__
from ..tables import format_time

AUDIT_FILE = "audit.log"


def sha256_file(path: str | Path) -> str:
    """Hex SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def relative(path: str | Path, job_dir: Path) -> str:
    """A path relative to the job folder where it lies inside it, else absolute."""
    full = Path(path).resolve()
    try:
        return full.relative_to(job_dir.resolve()).as_posix()
    except ValueError:
        return str(full)


def append_audit(
    job_dir: Path,
    command: str,
    inputs: Iterable[str | Path],
    outputs: Iterable[str | Path],
    options: Mapping[str, Any] | None = None,
    when: datetime | None = None,
    extra: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Append one entry to ``JOB/audit.log`` and return it.

    ``inputs`` are hashed as they are now; ``outputs`` are listed by path (folders too).
    The line is written with one ``write`` on a file opened for appending and synced,
    so entries are never interleaved or half-kept by a crash before the sync.
    """
    entry: dict[str, Any] = {
        "time": format_time(when or datetime.now(UTC)),
        "command": command,
        "inputs": {relative(p, job_dir): sha256_file(p) for p in inputs},
        "outputs": [relative(p, job_dir) for p in outputs],
        "options": dict(options or {}),
        "software": f"boretrace {__version__}",
        **dict(extra or {}),
    }
    line = (json.dumps(entry, sort_keys=False) + "\n").encode("utf-8")
    fd = os.open(job_dir / AUDIT_FILE, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
    try:
        os.write(fd, line)
        os.fsync(fd)
    finally:
        os.close(fd)
    return entry


def read_audit(job_dir: Path) -> list[dict[str, Any]]:
    """Every entry of the audit log, oldest first (empty when there is none yet)."""
    path = job_dir / AUDIT_FILE
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line]
