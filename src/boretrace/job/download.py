"""Downloading the tool into a job: the raw records land in ``raw/`` before anything else,
with ``download.json``, a clock check and an audit entry. Shared by ``boretrace device
download`` and the demo."""

from __future__ import annotations

import time
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path

from ..device.client import Client
from ..device.messages import Record
from ..fileio import write_json
from ..tables import format_time
from .audit import append_audit
from .folder import DOWNLOAD_FILE, RECORDS_FILE, add_clock_check, read_job
from .records import download_document


def clock_check(client: Client, job_dir: Path, pc_now: Callable[[], float]) -> float:
    """Read the tool clock against the PC's, record it in the job; returns tool − PC, s."""
    pc = pc_now()
    tool, _valid = client.get_time()
    add_clock_check(job_dir, datetime.fromtimestamp(pc, UTC), datetime.fromtimestamp(tool, UTC))
    return tool - pc


def download_to_job(
    client: Client,
    job_dir: str | Path,
    progress: Callable[[int, int], None] | None = None,
    pc_now: Callable[[], float] | None = None,
) -> list[Record]:
    """Download every record into ``JOB/raw/`` (resuming a partial download), write
    ``download.json``, check the clock after the run, and audit it."""
    job_dir = Path(job_dir)
    job = read_job(job_dir)  # refuse a folder that is not a job before touching the tool
    raw = job.file(RECORDS_FILE)
    records = client.download(raw, progress)
    info = client.info()
    when = datetime.fromtimestamp((pc_now or time.time)(), UTC)
    doc = download_document(raw.read_bytes(), info.serial, info.epoch, format_time(when))
    doc.update(round_trips=client.round_trips, retries=client.retried)
    write_json(job.file(DOWNLOAD_FILE), doc)
    clock_check(client, job_dir, pc_now or time.time)
    append_audit(
        job_dir,
        "device download",
        [raw],
        [raw, job.file(DOWNLOAD_FILE)],
        {"records": len(records)},
        when=when,
    )
    return records
