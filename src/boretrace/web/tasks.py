"""Long actions of the page (demo on, calibrate, download, process) run as tasks: a thread
each, with a step, a count and a message that the page polls, so no request waits for
them and a reload finds them again. One task per name runs at a time: starting a
running one again returns it (a double click does the work once)."""

from __future__ import annotations

import sys
import threading
import time
import traceback
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

from ..errors import InputError
from .said import Refusal, Said, coded, english, said


@dataclass
class Task:
    """One action's progress, written by its thread and read by the page."""

    name: str
    job: str | None = None
    """The job the task acts on (download, process), so that a tab of another job
    neither shows it nor starts it again over a different job."""
    state: str = "running"  # running, done, failed
    step: str = ""
    done: int = 0
    total: int = 0
    message: str = ""
    said: Said | str | None = None
    """The message as its code (web/said.py)."""
    result: dict[str, Any] | None = None
    started: float = field(default_factory=time.time)
    ended: float | None = None

    def progress(self, step: str, done: int = 0, total: int = 0) -> None:
        """What the action is doing now (``done`` of ``total`` where it counts)."""
        self.step, self.done, self.total = step, done, total

    def as_dict(self) -> dict[str, Any]:
        out = asdict(self)
        out["step_said"] = coded(self.step)  # the library's step, by its code where known
        out["elapsed_s"] = round((self.ended or time.time()) - self.started, 1)
        return out


Work = Callable[[Task], dict[str, Any]]


class Tasks:
    """The tasks of every signed-in session, by session and name: one user's tasks are
    neither shown to nor stopped by another."""

    def __init__(self, describe: Callable[[InputError], Said | str]) -> None:
        self._describe = describe
        self._lock = threading.Lock()
        self._tasks: dict[tuple[str, str], Task] = {}

    def start(self, owner: str, name: str, work: Work, job: str | None = None) -> Task:
        """Run ``work`` in a thread as task ``name`` of session ``owner`` (acting on
        ``job``), or return the one already running (a double click); refused while
        that one acts on another job (a tab of another job)."""
        with self._lock:
            running = self._tasks.get((owner, name))
            if running is not None and running.state == "running":
                if running.job != job:
                    raise Refusal("task.other_job", task=said(f"task.{name}"), job=running.job)
                return running
            task = self._tasks[(owner, name)] = Task(name, job)
        threading.Thread(target=self._run, args=(task, work), daemon=True).start()
        return task

    def _run(self, task: Task, work: Work) -> None:
        try:
            result = work(task)
            task.result, task.message = result, str(result.get("message", ""))
            task.said = result.get("said")
            task.state = "done"
        except InputError as exc:
            task.said = self._describe(exc)
            task.message, task.state = english(task.said), "failed"
        except Exception:  # the page must hear of it; the server keeps running
            traceback.print_exc(file=sys.stderr)
            task.said = said("internal")
            task.message, task.state = english(task.said), "failed"
        finally:
            task.ended = time.time()

    def running(self, owner: str | None, name: str) -> bool:
        """Whether session ``owner``'s task ``name`` runs (None: anyone's)."""
        return any(
            t.state == "running" and key[1] == name and owner in (None, key[0])
            for key, t in list(self._tasks.items())
        )

    def running_tasks(self, name: str) -> list[Task]:
        """Every session's running task ``name``."""
        return [t for k, t in list(self._tasks.items()) if k[1] == name and t.state == "running"]

    def get(self, owner: str, name: str) -> Task | None:
        return self._tasks.get((owner, name))

    def view(self, owner: str) -> dict[str, dict[str, Any]]:
        """Session ``owner``'s tasks, for the page."""
        return {k[1]: t.as_dict() for k, t in list(self._tasks.items()) if k[0] == owner}
