"""The workflow's rules as the database's own triggers (migration 0003), on SQLite and
PostgreSQL, so they hold for plain SQL too:

- an approved or imported run is final: no UPDATE or DELETE of its row, no INSERT,
  UPDATE or DELETE of its stations;
- a program and its legs are never changed or deleted; a leg uses a final run only;
- a wellbore's ``definitive_revision`` names one of its programs;
- the history (``events``) is append-only: no UPDATE, DELETE or TRUNCATE; on PostgreSQL
  each event records the ``session_user`` that wrote it (a trigger refuses any other).

The CHECK constraints (statuses, four eyes) are in db/schema.py. On PostgreSQL the
application role (:func:`grant_app_role`) has only the rights the software needs: no
TRUNCATE, no DDL (it owns nothing, so it cannot drop or disable a trigger), INSERT and
SELECT on the history.
"""

from __future__ import annotations

from sqlalchemy import text
from sqlalchemy.engine import Connection

FINAL = "('approved', 'imported')"
APPEND_ONLY = "the history is append-only: events are never updated or deleted"
RUN_FINAL = "an approved run is never changed: add a corrected run with --supersedes"
STATIONS_FINAL = "the stations of an approved run are never changed"
PROGRAM_FINAL = "a survey program is never changed: make a new revision"
LEG_NEEDS_FINAL = "a program uses approved runs only"
NO_SUCH_PROGRAM = "definitive_revision names no program of the wellbore"
WRONG_DB_USER = "an event records the session_user that writes it"

# (name, table, timing and events, condition or None, message) of the SQLite triggers
_SQLITE: list[tuple[str, str, str, str | None, str]] = [
    ("runs_final_update", "runs", "BEFORE UPDATE", f"OLD.status IN {FINAL}", RUN_FINAL),
    ("runs_final_delete", "runs", "BEFORE DELETE", f"OLD.status IN {FINAL}", RUN_FINAL),
    ("stations_final_insert", "run_stations", "BEFORE INSERT",
     f"(SELECT status FROM runs WHERE id = NEW.run_id) IN {FINAL}", STATIONS_FINAL),
    ("stations_final_update", "run_stations", "BEFORE UPDATE",
     f"(SELECT status FROM runs WHERE id = OLD.run_id) IN {FINAL} "
     f"OR (SELECT status FROM runs WHERE id = NEW.run_id) IN {FINAL}", STATIONS_FINAL),
    ("stations_final_delete", "run_stations", "BEFORE DELETE",
     f"(SELECT status FROM runs WHERE id = OLD.run_id) IN {FINAL}", STATIONS_FINAL),
    ("programs_no_update", "programs", "BEFORE UPDATE", None, PROGRAM_FINAL),
    ("programs_no_delete", "programs", "BEFORE DELETE", None, PROGRAM_FINAL),
    ("program_legs_no_update", "program_legs", "BEFORE UPDATE", None, PROGRAM_FINAL),
    ("program_legs_no_delete", "program_legs", "BEFORE DELETE", None, PROGRAM_FINAL),
    ("program_legs_final_run", "program_legs", "BEFORE INSERT",
     f"(SELECT status FROM runs WHERE id = NEW.run_id) NOT IN {FINAL}", LEG_NEEDS_FINAL),
    ("wellbores_definitive_insert", "wellbores", "BEFORE INSERT",
     "NEW.definitive_revision IS NOT NULL", NO_SUCH_PROGRAM),
    ("wellbores_definitive_update", "wellbores", "BEFORE UPDATE",
     "NEW.definitive_revision IS NOT NULL AND NOT EXISTS (SELECT 1 FROM programs WHERE "
     "wellbore_id = NEW.id AND revision = NEW.definitive_revision)", NO_SUCH_PROGRAM),
]  # fmt: skip

# (function, body) of the PostgreSQL trigger functions, and (trigger, table, when, function)
_PG_FUNCTIONS: dict[str, str] = {
    "boretrace_refuse": "BEGIN RAISE EXCEPTION '%', TG_ARGV[0]; END",
    "boretrace_run_final": f"""BEGIN
        IF OLD.status IN {FINAL} THEN RAISE EXCEPTION '{RUN_FINAL}'; END IF;
        IF TG_OP = 'DELETE' THEN RETURN OLD; END IF; RETURN NEW; END""",
    # statement-level, over the statement's rows (a COPY of 5 000 stations runs it once)
    "boretrace_stations_new_final": f"""BEGIN
        IF EXISTS (SELECT 1 FROM new_rows n JOIN runs r ON r.id = n.run_id
                   WHERE r.status IN {FINAL})
        THEN RAISE EXCEPTION '{STATIONS_FINAL}'; END IF; RETURN NULL; END""",
    "boretrace_stations_old_final": f"""BEGIN
        IF EXISTS (SELECT 1 FROM old_rows o JOIN runs r ON r.id = o.run_id
                   WHERE r.status IN {FINAL})
        THEN RAISE EXCEPTION '{STATIONS_FINAL}'; END IF; RETURN NULL; END""",
    "boretrace_leg_final_run": f"""BEGIN
        IF (SELECT status FROM runs WHERE id = NEW.run_id) NOT IN {FINAL}
        THEN RAISE EXCEPTION '{LEG_NEEDS_FINAL}'; END IF; RETURN NEW; END""",
    "boretrace_definitive": f"""BEGIN
        IF NEW.definitive_revision IS NOT NULL AND NOT EXISTS (SELECT 1 FROM programs
           WHERE wellbore_id = NEW.id AND revision = NEW.definitive_revision)
        THEN RAISE EXCEPTION '{NO_SUCH_PROGRAM}'; END IF; RETURN NEW; END""",
    "boretrace_event_db_user": f"""BEGIN
        IF NEW.db_user IS DISTINCT FROM session_user::text
        THEN RAISE EXCEPTION '{WRONG_DB_USER}'; END IF; RETURN NEW; END""",
}
_PG_TRIGGERS: list[tuple[str, str, str, str]] = [
    ("runs_final", "runs", "BEFORE UPDATE OR DELETE", "boretrace_run_final()"),
    ("programs_final", "programs", "BEFORE UPDATE OR DELETE",
     f"boretrace_refuse('{PROGRAM_FINAL}')"),
    ("program_legs_final", "program_legs", "BEFORE UPDATE OR DELETE",
     f"boretrace_refuse('{PROGRAM_FINAL}')"),
    ("program_legs_final_run", "program_legs", "BEFORE INSERT", "boretrace_leg_final_run()"),
    ("wellbores_definitive", "wellbores", "BEFORE INSERT OR UPDATE", "boretrace_definitive()"),
    ("events_db_user", "events", "BEFORE INSERT", "boretrace_event_db_user()"),
]  # fmt: skip
_PG_STATION_TRIGGERS: list[tuple[str, str, str, str]] = [
    ("stations_final_insert", "AFTER INSERT", "NEW TABLE AS new_rows",
     "boretrace_stations_new_final()"),
    ("stations_final_update_new", "AFTER UPDATE", "NEW TABLE AS new_rows",
     "boretrace_stations_new_final()"),
    ("stations_final_update_old", "AFTER UPDATE", "OLD TABLE AS old_rows",
     "boretrace_stations_old_final()"),
    ("stations_final_delete", "AFTER DELETE", "OLD TABLE AS old_rows",
     "boretrace_stations_old_final()"),
]  # fmt: skip
NO_TRUNCATE = ("events", "runs", "run_stations", "programs", "program_legs")


def create_rules(conn: Connection) -> None:
    """Create the triggers (the history's append-only ones exist since 0001)."""
    if conn.dialect.name == "sqlite":
        for name, table, when, condition, message in _SQLITE:
            where = f" WHEN {condition}" if condition else ""
            conn.execute(
                text(
                    f"CREATE TRIGGER {name} {when} ON {table} FOR EACH ROW{where} "
                    f"BEGIN SELECT RAISE(ABORT, '{message}'); END"
                )
            )
        return
    for name, body in _PG_FUNCTIONS.items():
        conn.execute(
            text(f"CREATE FUNCTION {name}() RETURNS trigger LANGUAGE plpgsql AS $$ {body} $$")
        )
    for name, table, when, function in _PG_TRIGGERS:
        conn.execute(
            text(
                f"CREATE TRIGGER {name} {when} ON {table} FOR EACH ROW EXECUTE FUNCTION {function}"
            )
        )
    for name, when, tables, function in _PG_STATION_TRIGGERS:
        conn.execute(
            text(
                f"CREATE TRIGGER {name} {when} ON run_stations REFERENCING {tables} "
                f"FOR EACH STATEMENT EXECUTE FUNCTION {function}"
            )
        )
    for table in NO_TRUNCATE:
        message = APPEND_ONLY if table == "events" else f"{table} is never truncated"
        conn.execute(
            text(
                f"CREATE TRIGGER {table}_no_truncate BEFORE TRUNCATE ON {table} "
                f"FOR EACH STATEMENT EXECUTE FUNCTION boretrace_refuse('{message}')"
            )
        )


# What the application role may do, table by table (PostgreSQL).
APP_RIGHTS: dict[str, str] = {
    "alembic_version": "SELECT",
    "users": "SELECT, INSERT, UPDATE",
    "sites": "SELECT, INSERT, UPDATE",
    "wells": "SELECT, INSERT, UPDATE",
    "wellbores": "SELECT, INSERT, UPDATE",
    "runs": "SELECT, INSERT, UPDATE",
    "run_stations": "SELECT, INSERT",
    "programs": "SELECT, INSERT",
    "program_legs": "SELECT, INSERT",
    "events": "SELECT, INSERT",
    "history_head": "SELECT, UPDATE",
}


def grant_app_role(conn: Connection, role: str) -> None:
    """Give ``role`` exactly :data:`APP_RIGHTS` (and the sequences of the row ids), taking
    away anything else it had on the tables (run as the owner, after each migration)."""
    quoted = conn.dialect.identifier_preparer.quote(role)
    conn.execute(text(f"GRANT CONNECT ON DATABASE {_database(conn)} TO {quoted}"))
    conn.execute(text(f"GRANT USAGE ON SCHEMA public TO {quoted}"))
    conn.execute(text(f"REVOKE ALL ON ALL TABLES IN SCHEMA public FROM {quoted}"))
    for table, rights in APP_RIGHTS.items():
        conn.execute(text(f"GRANT {rights} ON {table} TO {quoted}"))
    conn.execute(text(f"GRANT USAGE, SELECT ON ALL SEQUENCES IN SCHEMA public TO {quoted}"))


def _database(conn: Connection) -> str:
    name = conn.execute(text("SELECT current_database()")).scalar_one()
    return conn.dialect.identifier_preparer.quote(name)
