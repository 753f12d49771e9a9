"""The page's state: the work folder, the open job, the device link, the demo, the
download in progress. One user, one browser: every device request holds one lock."""

from __future__ import annotations

import secrets
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..device.client import Client, DeviceError, LinkError
from ..errors import InputError
from ..job.download import download_to_job
from ..job.folder import JOB_FILE
from .demo import DemoInstrument
from .paths import safe_name

LOCK_WAIT_S = 5.0


@dataclass
class Download:
    """Progress of the download thread (read by the progress endpoint without the lock)."""

    state: str = "idle"  # idle, running, done, failed
    done: int = 0
    total: int = 0
    message: str = ""


@dataclass
class Session:
    """Everything the handlers share."""

    workdir: Path
    token: str = field(default_factory=lambda: secrets.token_urlsafe(32))
    client: Client | None = None
    port: str | None = None
    job_name: str | None = None
    demo: DemoInstrument | None = None
    download: Download = field(default_factory=Download)
    lock: threading.Lock = field(default_factory=threading.Lock)

    @property
    def jobs_dir(self) -> Path:
        return self.workdir / "jobs"

    @property
    def calibration_dir(self) -> Path:
        """The calibration being prepared (cal.json and its report), before it is saved."""
        return self.workdir / "calibration"

    @property
    def uploads_dir(self) -> Path:
        return self.workdir / "uploads"

    def job_dir(self) -> Path:
        """The open job's folder, or an InputError."""
        if self.job_name is None:
            raise InputError("no job is open: create or open one on the Job page")
        return self.jobs_dir / self.job_name

    def open_job(self, name: str) -> Path:
        """Open an existing job by its folder name."""
        folder = self.jobs_dir / safe_name(name, "job")
        if not (folder / JOB_FILE).exists():
            raise InputError(f"there is no job {name!r}", field="job")
        self.job_name = name
        return folder

    def pc_now(self) -> float:
        """The PC's clock (the simulator's in demo mode)."""
        return self.demo.now() if self.demo is not None else time.time()

    @contextmanager
    def device(self) -> Iterator[Client]:
        """The connected client, held alone; link and tool errors become InputErrors."""
        if not self.lock.acquire(timeout=LOCK_WAIT_S):
            raise InputError("the tool is busy (a download is running): try again later")
        try:
            if self.client is None:
                raise InputError("not connected: choose a port and connect", field="port")
            try:
                yield self.client
            except LinkError as exc:
                raise InputError(str(exc), self.port) from None
            except DeviceError as exc:
                raise InputError(f"the tool refused: {exc}", self.port) from None
        finally:
            self.lock.release()

    def connect(self, port: str) -> None:
        """Open a link to ``port`` (closing any earlier one)."""
        self.disconnect()
        try:
            client = Client(port, timeout_s=1.0)
        except LinkError as exc:
            raise InputError(str(exc), field="port") from None
        with self.lock:
            self.client, self.port = client, port

    def disconnect(self) -> None:
        with self.lock:
            if self.client is not None:
                self.client.close()
            self.client, self.port = None, None

    def start_download(self, after: Callable[[], None]) -> None:
        """Download the tool into the open job in a thread; ``after`` runs first (the demo
        takes its module off the link)."""
        job = self.job_dir()
        if self.download.state == "running":
            raise InputError("a download is already running")
        if self.client is None:
            raise InputError("not connected: choose a port and connect", field="port")
        self.download = Download("running")
        progress = self.download

        def work() -> None:
            try:
                after()
                with self.device() as client:
                    progress.total = client.info().records

                    def step(n: int, total: int) -> None:
                        progress.done, progress.total = n, total

                    records = download_to_job(client, job, step, self.pc_now)
                progress.done = progress.total = len(records)
                progress.message = f"{len(records)} records downloaded and verified"
                progress.state = "done"
            except (InputError, OSError, ValueError) as exc:
                progress.message, progress.state = str(exc), "failed"

        threading.Thread(target=work, daemon=True).start()

    def close(self) -> None:
        """Close the link and stop the demo."""
        self.disconnect()
        self.set_demo(False)

    def set_demo(self, on: bool) -> None:
        """Start or stop the simulator and the virtual module."""
        if on and self.demo is None:
            self.demo = DemoInstrument.start(self.workdir / "demo")
        elif not on and self.demo is not None:
            if self.port == self.demo.port:
                self.disconnect()
            self.demo.stop()
            self.demo = None

    def state(self) -> dict[str, Any]:
        """What the page shows in its header."""
        return {
            "demo": self.demo is not None,
            "demo_port": self.demo.port if self.demo else None,
            "port": self.port,
            "job": self.job_name,
            "download": self.download.state,
        }
