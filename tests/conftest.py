"""Shared test fixtures: a virtual probe calibrated on a virtual turntable; and, with
BORETRACE_NO_SKIP=1 (as `.ci/run` sets it), every skip is a failure."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from boretrace.calibration import Calibration, calibrate
from boretrace.calibration.data import rotation_data, six_position_data
from boretrace.earth import Site
from boretrace.sensors import SensorModel
from boretrace.sim.probe import NoiseSpec, random_probe
from boretrace.sim.turntable import Turntable, rotation_table, six_position_table
from boretrace.tables import ROTATION, SIX_POSITION, read_table, write_table


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo) -> object:
    """In CI a skipped test (importorskip, skipif, a missing build) is a test that did not
    run: report it as failed, with the reason it gave."""
    outcome = yield
    report = outcome.get_result()
    if (
        os.environ.get("BORETRACE_NO_SKIP") == "1"
        and report.skipped
        and not hasattr(report, "wasxfail")
    ):
        report.outcome = "failed"
        report.longrepr = f"skipped, and skips are failures here: {report.longrepr}"


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector: pytest.Collector) -> object:
    """The same for a whole module skipped while it is collected (importorskip)."""
    outcome = yield
    report = outcome.get_result()
    if os.environ.get("BORETRACE_NO_SKIP") == "1" and report.skipped:
        report.outcome = "failed"
        report.longrepr = f"skipped, and skips are failures here: {report.longrepr}"


@dataclass
class CalCase:
    probe: SensorModel
    noise: NoiseSpec
    site: Site
    table: Turntable
    six_path: Path
    rot_path: Path
    cal: Calibration


def run_calibration(
    tmp_path: Path,
    seed: int = 1,
    latitude: float = 34.0,
    noise: NoiseSpec | None = None,
    level_arcmin: float | None = None,
    turn_durations: tuple[float, float] = (60.0, 60.0),
    earth_rate: float | None = None,
    heading_sign: float = 1.0,
) -> CalCase:
    """Simulate both tables to CSV, read them back and calibrate (the CLI's path)."""
    rng = np.random.default_rng(seed)
    probe = random_probe(rng)
    noise = NoiseSpec.quiet() if noise is None else noise
    site = (
        Site(latitude, 200.0)
        if earth_rate is None
        else Site(latitude, 200.0, earth_rate_deg_h=earth_rate)
    )
    table = Turntable.random(rng)
    if level_arcmin is not None:
        table = Turntable(level_arcmin, table.level_error_azimuth_deg, table.north_offset_deg)
    six = six_position_table(probe, noise, site, table, rng)
    six["heading_deg"] = [heading_sign * h for h in six["heading_deg"]]
    rot = rotation_table(probe, noise, site, table, rng, turn_durations)
    six_path, rot_path = tmp_path / f"six_{seed}.csv", tmp_path / f"rot_{seed}.csv"
    write_table(six_path, six)
    write_table(rot_path, rot)
    data = six_position_data(read_table(six_path, SIX_POSITION))
    rdata = rotation_data(read_table(rot_path, ROTATION))
    return CalCase(probe, noise, site, table, six_path, rot_path, calibrate(data, rdata, site))


@pytest.fixture
def cal_case(tmp_path: Path) -> CalCase:
    return run_calibration(tmp_path)


# The survey database (tests/test_db*.py): every test runs on SQLite and on a real
# PostgreSQL server (boretrace.db.pg_server starts a throwaway one from Debian's postgresql
# package for the session); without the server the PostgreSQL cases skip, which
# BORETRACE_NO_SKIP=1 turns into failures.
DB_BACKENDS = ("sqlite", "postgresql")


PG_OWNER, PG_APP = "boretrace_owner", "boretrace_app"
"""The roles of a team's set-up (docs/database.md): the owner runs the migrations, the
application role has only the rights the software needs."""


@pytest.fixture(scope="session")
def pg_admin_url():
    import psycopg

    from boretrace.db.pg_server import pg_bin, throwaway_postgres

    if pg_bin() is None:
        pytest.skip("no PostgreSQL server (apt-get install postgresql)")
    with throwaway_postgres() as url:
        with psycopg.connect(url, autocommit=True) as conn:
            for role in (PG_OWNER, PG_APP):
                conn.execute(f"CREATE ROLE {role} LOGIN")
        yield url


def as_role(url: str, role: str) -> str:
    """``url`` with another user (the throwaway server trusts every local role)."""
    scheme, rest = url.split("://", 1)
    return f"{scheme}://{role}@{rest.split('@', 1)[1]}"


def empty_pg_database(request, prefix: str, owner: str | None = PG_OWNER) -> str:
    """A new, empty database on the throwaway server, owned by ``owner`` (None: the
    administrator), dropped after the test; its URL as the administrator."""
    import psycopg

    admin = request.getfixturevalue("pg_admin_url")
    name = f"{prefix}_{os.getpid()}_{abs(hash(request.node.nodeid)) % 10**9}"
    with psycopg.connect(admin, autocommit=True) as conn:
        conn.execute(f"DROP DATABASE IF EXISTS {name} WITH (FORCE)")
        conn.execute(f"CREATE DATABASE {name}" + (f" OWNER {owner}" if owner else ""))

    def drop() -> None:
        with psycopg.connect(admin, autocommit=True) as conn:
            conn.execute(f"DROP DATABASE IF EXISTS {name} WITH (FORCE)")

    request.addfinalizer(drop)
    return admin.rsplit("/", 1)[0] + f"/{name}"


@pytest.fixture(params=DB_BACKENDS)
def db_url(request, tmp_path):
    """A fresh, empty database URL on each backend (not yet initialised)."""
    if request.param == "sqlite":
        yield f"sqlite:///{tmp_path / 'boretrace.db'}"
        return
    yield as_role(empty_pg_database(request, "t"), PG_OWNER)


@pytest.fixture
def pg_url(request):
    """A fresh, empty database on the PostgreSQL server only (the owner's URL)."""
    return as_role(empty_pg_database(request, "t"), PG_OWNER)


@pytest.fixture
def app_db(db_url):
    """An initialised database as the software uses it: on PostgreSQL built by the owner
    role and opened as the application role (its rights only); on SQLite the file.
    Yields (database, owner URL)."""
    from boretrace.db.engine import migrate, open_database

    if db_url.startswith("sqlite"):
        database = open_database(db_url, create=True)
    else:
        migrate(db_url, app_role=PG_APP)
        database = open_database(as_role(db_url, PG_APP))
    yield database, db_url
    database.close()


@pytest.fixture(scope="session")
def db_jobs(tmp_path_factory):
    """Processed job runs and offset surveys (tests/db_jobs.py), built once."""
    from db_jobs import build_db_jobs

    return build_db_jobs(tmp_path_factory.mktemp("db_jobs"))
