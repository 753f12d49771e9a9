"""``boretrace db`` through the command line, on SQLite and PostgreSQL: the whole
workflow (init, add-run, submit, approve by another user, program, definitive, list,
show, history, export/import, clearance), and refusals as one line with exit status 2."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner
from db_jobs import WELL

from boretrace.cli import main


def run(args, code=0, env=None):
    result = CliRunner().invoke(main, [str(a) for a in args], env=env)
    assert result.exit_code == code, result.output + str(result.exception)
    assert "Traceback" not in result.output
    if code == 2:
        lines = [line for line in result.output.splitlines() if line.startswith("error:")]
        assert len(lines) == 1, result.output
    return result


def add_users(db, admin="root"):
    """ann a surveyor, bob and carl reviewers (command line only), made by the admin."""
    for name, role in (("ann", "surveyor"), ("bob", "reviewer"), ("carl", "admin")):
        run(["db", "user", "add", name, "--role", role, "--no-password", *db, "--user", admin])


def test_the_workflow_from_the_command_line(db_url, db_jobs, tmp_path):
    db = ["--db", db_url]
    assert "root is the first admin" in run(["db", "init", *db, "--user", "root"]).output
    assert "nothing to do" in run(["db", "init", *db, "--user", "root"]).output
    refused = run(["db", "add-run", db_jobs.job, db_jobs.run_in, *db, "--user", "ann"], 2).output
    assert "ann is not a user of this database with a role" in refused
    add_users(db)
    out = run(["db", "add-run", db_jobs.job, db_jobs.run_in, *db, "--user", "ann"]).output
    assert "added run 1 (draft)" in out
    again = run(["db", "add-run", db_jobs.job, db_jobs.run_in, *db, "--user", "ann"], 2)
    assert "already in the database as run 1" in again.output
    run(["db", "submit", "1", *db], env={"BORETRACE_USER": "ann"})
    refused = run(["db", "approve", "1", *db, "--user", "ann"], 2).output
    assert "ann is a surveyor: this needs a role of reviewer or admin" in refused
    run(["db", "approve", "1", *db, "--user", "bob", "--comment", "in/out pass"])
    bad = run(["db", "program", WELL, "--leg", "1:10-800", *db, "--user", "bob"], 2).output
    assert "starts at the surface, MD 0" in bad
    run(["db", "program", WELL, "--leg", "1", *db, "--user", "bob"])
    survey, cov = tmp_path / "definitive.csv", tmp_path / "cov.csv"
    out = run(["db", "definitive", WELL, *db, "-o", survey, "--cov", cov]).output
    assert "program revision 1, 16 stations" in out and survey.is_file() and cov.is_file()
    assert survey.read_text().splitlines()[0] == "md_m,inc_deg,azi_deg,leg,run,azi_ref"
    listing = run(["db", "list", *db]).output
    assert "approved" in listing and "definitive: program revision 1" in listing
    shown = run(["db", "show", "1", *db]).output
    assert "bob approve (in/out pass)" in shown and "raw records sha256" in shown
    assert "leg 1: run 1 0-800 m" in run(["db", "show", WELL, *db]).output
    history = tmp_path / "history.json"
    run(["db", "history", WELL, *db, "-o", history])
    actions = [e["action"] for e in json.loads(history.read_text())["events"]]
    assert actions == ["add wellbore", "add-run", "submit", "approve", "program"]
    for k, (name, path) in enumerate(db_jobs.offsets.items()):
        run(["db", "add-survey", path, "--well", name, "--model", "GYRO-NS", "--slot",
             f"{15 * (k + 1)},5", *db, "--user", "ann"])  # fmt: skip
        run(["db", "submit", str(k + 2), *db, "--user", "ann"])
        run(["db", "approve", str(k + 2), *db, "--user", "bob"])
        run(["db", "program", name, "--leg", str(k + 2), *db, "--user", "bob"])
    # four eyes: an admin who added and submitted a run does not approve it
    run(["db", "add-run", db_jobs.job, db_jobs.run_out, *db, "--user", "carl"])
    run(["db", "submit", "4", *db, "--user", "ann"])
    refused = run(["db", "approve", "4", *db, "--user", "carl"], 2).output
    assert "was added by carl: the approval must come from someone else" in refused
    table = tmp_path / "clearance.csv"
    out = run(["db", "clearance", "--reference", WELL, *db, "-o", table]).output
    assert "OFF-A: minimum SF" in out and "OFF-B: minimum SF" in out and table.is_file()
    meta = json.loads((tmp_path / "clearance.csv.meta.json").read_text())
    assert meta["wells"].startswith("database ") and meta["reference"] == WELL
    one = run(["db", "clearance", "--reference", WELL, "--offset", "OFF-B", *db,
               "-o", tmp_path / "one.csv"]).output  # fmt: skip
    assert "OFF-A" not in one and "OFF-B: minimum SF" in one
    changed = run(["db", "site", "field", "--dip", "50", "--declination", "-2",
                   "--total-field", "50000", *db, "--user", "ann"]).output  # fmt: skip
    assert "magnetic_dip_deg 50.0" in changed
    half = run(["db", "site", "field", "--dip", "10", *db, "--user", "ann"])
    assert half.exit_code == 0
    assert (
        "a new site needs --latitude" in run(["db", "site", "new", *db, "--user", "ann"], 2).output
    )
    exported = tmp_path / "field.json"
    run(["db", "export", *db, "-o", exported])
    other = ["--db", tmp_path / "other.db"]
    run(["db", "init", *other, "--user", "carl"])
    assert "4 runs" in run(["db", "import", exported, *other, "--user", "carl"]).output
    again = run(["db", "import", exported, *other, "--user", "carl"], 2).output
    assert "already in the database" in again
    assert "imported, approved elsewhere by bob" in run(["db", "show", "1", *other]).output
    assert "imported as a draft (submitted elsewhere)" in run(["db", "show", "4", *other]).output
    assert "everything matches" in run(["db", "verify", *other]).output
    assert "everything matches" in run(["db", "verify", *db]).output


def test_refusals_are_one_line(tmp_path, db_jobs):
    missing = ["--db", tmp_path / "none.db"]
    assert "no database here" in run(["db", "list", *missing], 2).output
    assert not (tmp_path / "none.db").exists()
    assert "unknown database URL scheme" in run(["db", "list", "--db", "mysql://x/y"], 2).output
    db = ["--db", tmp_path / "b.db"]
    run(["db", "init", *db, "--user", "root"])
    add_users(db)
    assert "no run '7'" in run(["db", "submit", "7", *db, "--user", "ann"], 2).output
    assert "no wellbore 'X'" in run(["db", "definitive", "X", *db], 2).output
    assert "expected RUN[:FROM-TO]" in run(["db", "program", "X", "--leg", "1:a", *db], 2).output
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "boretrace-field", "version": 2}\n')
    assert "not a valid field export" in run(["db", "import", bad, *db, "--user", "carl"], 2).output


@pytest.mark.parametrize(
    "command",
    ["init", "upgrade", "verify", "restore", "site", "add-run", "add-survey", "list", "show",
     "submit", "approve", "reject", "program", "definitive", "export", "import", "history",
     "clearance"],
)  # fmt: skip
def test_every_db_command_has_help(command):
    assert "--db" in run(["db", command, "--help"]).output


def test_db_clearance_never_writes_over_the_database(tmp_path):
    """`db clearance` and `clearance --db` share one scan: the database file is an input."""
    db = tmp_path / "field.db"
    run(["db", "init", "--db", db])
    before = db.read_bytes()
    for args in (["db", "clearance", "--db", db], ["clearance", "--db", db]):
        result = run([*args, "--reference", WELL, "-o", db], code=2)
        assert "input" in result.output and "Traceback" not in result.output
    assert db.read_bytes() == before
