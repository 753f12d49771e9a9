"""The page's state: the work folder, the open job, the tool link and what the tool last
said, the demo, the tasks. One user, one browser. The tool has a lock of its own: a
request that talks to it waits only for another request to the tool, never for a
calibration or a processing run, and the page's other state is read without it."""

from __future__ import annotations

import dataclasses
import secrets
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from ..device.client import Client, DeviceError, LinkError
from ..errors import InputError
from ..job.folder import JOB_FILE
from ..tables import format_time
from .auth import Auth
from .demo import DemoInstrument
from .messages import for_page
from .paths import safe_name
from .tasks import Tasks

LOCK_WAIT_S = 5.0
"""How long a tool request waits for another one (a status poll) before it says busy."""

SCAN_TIMEOUT_S = 0.3


def iso(t: float) -> str:
    return format_time(datetime.fromtimestamp(t, UTC))


@dataclass
class Link:
    """The open link and what the tool said last (shown after a reload without asking)."""

    port: str
    client: Client
    info: dict[str, Any]
    tool_time: str | None
    status: dict[str, Any] | None = None

    def view(self) -> dict[str, Any]:
        return {
            "port": self.port,
            "info": self.info,
            "tool_time": self.tool_time,
            "status": self.status,
        }


@dataclass
class Session:
    """Everything the handlers share."""

    workdir: Path
    token: str = field(default_factory=lambda: secrets.token_urlsafe(32))
    allowed_hosts: set[str] = field(default_factory=set)
    link: Link | None = None
    scanned: dict[str, str | None] = field(default_factory=dict)
    job_name: str | None = None
    demo: DemoInstrument | None = None
    upload_names: dict[str, str] = field(default_factory=dict)
    heat_plan: dict[str, Any] | None = None
    tool_lock: threading.Lock = field(default_factory=threading.Lock)
    state_lock: threading.Lock = field(default_factory=threading.Lock)
    db_url: str | None = None
    db_create: bool = False
    auth: Auth = field(default_factory=lambda: Auth(False))
    tasks: Tasks = field(init=False)
    _db: Any = None
    _db_lock: threading.Lock = field(default_factory=threading.Lock)

    def __post_init__(self) -> None:
        self.tasks = Tasks(self.describe)

    def describe(self, exc: InputError) -> str:
        """An error in the page's words (messages.for_page)."""
        return for_page(exc, self.upload_names)

    def database(self) -> Any:
        """The survey database (opened on first use, kept open; the default file in the
        work folder is created then)."""
        from ..db.engine import open_database

        with self._db_lock:
            if self._db is None:
                self._db = open_database(self.db_url, create=self.db_create)
            return self._db

    def check_password(self, user: str, password: str) -> str | None:
        """The user's role when the password is theirs (db.users.check_password)."""
        from ..db.users import check_password

        account = check_password(self.database(), user, password)
        return account.role if account is not None else None

    def credential_stamp(self, user: str) -> str | None:
        """The user's credential stamp (db.users.credential_stamp): sessions end when it
        changes."""
        from ..db.users import credential_stamp

        return credential_stamp(self.database(), user)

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

    # ---- the tool ----

    @contextmanager
    def device(self) -> Iterator[Link]:
        """The open link, held alone; link and tool errors become InputErrors."""
        if self.tasks.running("download"):
            raise InputError("the tool is busy downloading: wait until the download is done")
        if not self.tool_lock.acquire(timeout=LOCK_WAIT_S):
            raise InputError("the tool is busy with another request: try again")
        try:
            link = self.link
            if link is None:
                raise InputError("not connected: scan the ports and connect", field="port")
            try:
                yield link
            except LinkError as exc:
                raise InputError(f"no answer from the tool: {exc}", link.port) from None
            except DeviceError as exc:
                raise InputError(f"the tool refused: {exc}", link.port) from None
        finally:
            self.tool_lock.release()

    def remember(self, link: Link) -> dict[str, Any]:
        """Ask INFO and the clock (tool lock held) and keep them for the page."""
        info = link.client.info()
        tool, valid = link.client.get_time()
        link.info = dataclasses.asdict(info)
        link.tool_time = iso(tool) if valid else None
        return link.view()

    def scan(self, names: list[str]) -> dict[str, str | None]:
        """Ask each port for INFO (the connected one answers from what it said last)."""
        found: dict[str, str | None] = {}
        for name in names:
            link = self.link
            if link is not None and name == link.port:
                found[name] = _describe(link.info)
                continue
            try:
                with Client(name, timeout_s=SCAN_TIMEOUT_S, retries=1) as c:
                    found[name] = _describe(dataclasses.asdict(c.info()))
            except (LinkError, DeviceError, OSError, ValueError):
                found[name] = None
        self.scanned = found
        return found

    def connect(self, port: str) -> dict[str, Any]:
        """Open a link to a scanned port that answered as a tool; the earlier link stays
        open until the new one has answered INFO."""
        if port not in self.scanned:
            raise InputError(f"{port} is not in the scan: scan the ports first", field="port")
        if self.scanned[port] is None:
            raise InputError(
                f"{port} did not answer as a boretrace tool: check the cable and that the "
                "tool is powered, then scan again",
                field="port",
            )
        if self.tasks.running("download"):
            raise InputError("a download is running: wait until it is done", field="port")
        with self.tool_lock:
            if self.link is not None and self.link.port == port:
                return self.remember(self.link)
            try:
                client = Client(port, timeout_s=1.0)
                info = client.info()
                tool, valid = client.get_time()
            except (LinkError, DeviceError, OSError) as exc:
                raise InputError(f"{port} did not answer: {exc}", field="port") from None
            if self.link is not None:
                self.link.client.close()
            self.link = Link(port, client, dataclasses.asdict(info), iso(tool) if valid else None)
            return self.link.view()

    def disconnect(self) -> None:
        with self.tool_lock:
            if self.link is not None:
                self.link.client.close()
            self.link = None

    # ---- demo and state ----

    def close(self) -> None:
        """Close the link and stop the demo."""
        self.disconnect()
        self.set_demo(False)
        with self._db_lock:
            if self._db is not None:
                self._db.close()
                self._db = None

    def set_demo(self, on: bool, progress: Callable[[str, int, int], None] | None = None) -> None:
        """Start or stop the simulator and the virtual module."""
        if on and self.demo is None:
            self.demo = DemoInstrument.start(self.workdir / "demo", progress=progress)
        elif not on and self.demo is not None:
            if self.link is not None and self.link.port == self.demo.port:
                self.disconnect()
            self.scanned.pop(self.demo.port, None)
            self.demo.stop()
            self.demo = None

    def state(self) -> dict[str, Any]:
        """Everything the page shows, so that a reload finds it again (no tool access)."""
        link = self.link
        return {
            "demo": self.demo is not None,
            "demo_port": self.demo.port if self.demo else None,
            "link": link.view() if link is not None else None,
            "ports": [{"port": p, "tool": d} for p, d in self.scanned.items()],
            "job": self.job_name,
            "calibration": (self.calibration_dir / "cal.json").exists(),
            "heat_plan": self.heat_plan,
            "tasks": self.tasks.view(),
        }


def _describe(info: dict[str, Any]) -> str:
    return f"boretrace tool, serial {info['serial']}, firmware {info['firmware']}"
