"""A consistent copy of the whole database while others keep working (``db backup``).

- SQLite: the online backup API (``sqlite3.Connection.backup``), all pages in one step
  under a read lock, so the copy is one committed state: a writer's transaction is in it
  entirely or not at all (writers wait for the lock, up to their 30 s busy timeout, while
  the pages are copied). The copy is checked (``PRAGMA quick_check``) and then moved into
  place, so a failed backup leaves no file.
- PostgreSQL: ``pg_dump --format=custom`` (on the PATH, else Debian's
  ``/usr/lib/postgresql/*/bin``), which reads one snapshot of the database in a
  repeatable-read transaction while the server goes on; restore with ``pg_restore -d
  URL FILE``. The password, if the URL has one, goes to pg_dump in ``PGPASSWORD``, not
  on its command line. Without pg_dump, a database of one site is backed up as the
  field JSON of ``db export`` (one transaction, restored with ``db import``).
"""

from __future__ import annotations

import os
import shutil
import sqlite3
import subprocess
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path

from sqlalchemy.engine import make_url

from .engine import Database, shown
from .errors import DbError


@dataclass(frozen=True)
class Backup:
    """What ``backup`` wrote: the file, how (``sqlite-backup-api``, ``pg_dump`` or
    ``field-json``) and, where it is read back, the runs and events the copy holds."""

    path: Path
    method: str
    runs: int | None = None
    events: int | None = None


def backup(db: Database, out: str | Path) -> Backup:
    """Back the database up to ``out`` while it is in use."""
    out = Path(out)
    if db.dialect == "sqlite":
        return _sqlite(db, out)
    return _postgres(db, out)


def _sqlite(db: Database, out: Path) -> Backup:
    return _sqlite_file(Path(db.url.removeprefix("sqlite:///")), out)


def _sqlite_file(source: Path, out: Path) -> Backup:
    if out.resolve() == source.resolve():
        raise DbError("the backup must not replace the database itself", out)
    part = out.with_name(f".{out.name}.part")
    part.unlink(missing_ok=True)
    try:
        with closing(sqlite3.connect(source, timeout=30)) as src:
            with closing(sqlite3.connect(part)) as dst:
                src.backup(dst)  # pages=-1: every page in one step, one committed state
        with closing(sqlite3.connect(part)) as copy:
            check = copy.execute("PRAGMA quick_check").fetchone()[0]
            if check != "ok":
                raise DbError(f"the copy does not check out ({check}); nothing was kept", out)
            runs = copy.execute("SELECT count(*) FROM runs").fetchone()[0]
            events = copy.execute("SELECT count(*) FROM events").fetchone()[0]
        os.replace(part, out)
    except sqlite3.Error as exc:
        raise DbError(f"the backup failed ({exc}); nothing was kept", out) from None
    finally:
        part.unlink(missing_ok=True)
    return Backup(out, "sqlite-backup-api", runs, events)


def backup_url(url: str, out: Path) -> Backup:
    """Back up the database at ``url`` whatever its schema revision (before a migration):
    the SQLite backup API, or pg_dump (needed here: the field JSON needs the newest
    schema)."""
    if url.startswith("sqlite"):
        return _sqlite_file(Path(url.removeprefix("sqlite:///")), Path(out))
    if pg_dump_path() is None:
        raise DbError(
            "no pg_dump to back the database up before the upgrade: install "
            "postgresql-client (or give --no-backup); nothing was changed",
            shown(url),
        )
    return _postgres_url(url, Path(out))


def pg_dump_path() -> Path | None:
    """pg_dump on the PATH, else the newest of Debian's server packages, or None."""
    found = shutil.which("pg_dump")
    if found:
        return Path(found)
    from .pg_server import pg_bin

    bindir = pg_bin()
    return bindir / "pg_dump" if bindir is not None and (bindir / "pg_dump").exists() else None


def _postgres(db: Database, out: Path) -> Backup:
    if pg_dump_path() is None:
        return _field_json(db, out)
    return _postgres_url(db.url, out)


def _postgres_url(db_url: str, out: Path) -> Backup:
    dump = pg_dump_path()
    url = make_url(db_url).set(drivername="postgresql")
    env = dict(os.environ)
    if url.password:
        env["PGPASSWORD"] = str(url.password)
    target = url.set(password=None).render_as_string(hide_password=False)
    part = out.with_name(f".{out.name}.part")
    part.unlink(missing_ok=True)
    try:
        done = subprocess.run(
            [str(dump), "--format=custom", "--no-owner", f"--file={part}", f"--dbname={target}"],
            capture_output=True,
            text=True,
            env=env,
        )
        if done.returncode != 0:
            last = (done.stderr.strip().splitlines() or ["no message"])[-1]
            raise DbError(f"pg_dump failed ({last}); nothing was kept", shown(db_url))
        os.replace(part, out)
    finally:
        part.unlink(missing_ok=True)
    return Backup(out, "pg_dump")


def _field_json(db: Database, out: Path) -> Backup:
    """No pg_dump: the field JSON of the database's one site (``db import`` restores it)."""
    from .field import export_field, write_field

    try:
        doc = export_field(db)
    except DbError as exc:
        raise DbError(
            f"no pg_dump here, and the logical backup covers one site: {exc.message} "
            "(install postgresql-client, or `db export --site NAME` each site)",
            shown(db.url),
        ) from None
    write_field(doc, out)
    return Backup(out, "field-json", len(doc["runs"]), len(doc["history"]))
