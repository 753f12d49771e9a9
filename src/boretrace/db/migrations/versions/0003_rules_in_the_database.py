"""The rules in the database and tamper evidence: CHECK constraints on the run statuses
(``imported`` added) and the four-eyes rule; triggers refusing changes to approved runs,
their stations and programs (db/rules.py); TRUNCATE refused on PostgreSQL; each run's
stations digest; the history as a hash chain with its head, and the database user that
wrote each event (PostgreSQL's session_user); a user may be disabled.

Existing rows get their digests and the chain computed here. A database whose approved
runs break the four-eyes rule (approved by their author) cannot take the constraint:
the upgrade then fails, naming the constraint, and leaves the database as it was.

One-way: downgrading is restoring the backup ``db upgrade`` made first.

Revision ID: 0003
Revises: 0002
"""

import sqlalchemy as sa
from alembic import op

from boretrace.db.digests import GENESIS, event_sha256, stations_sha256
from boretrace.db.rules import create_rules
from boretrace.db.schema import FOUR_EYES_CHECK, STATUS_CHECK

revision = "0003"
down_revision = "0002"
branch_labels = None
depends_on = None


def upgrade() -> None:
    conn = op.get_bind()
    sqlite = conn.dialect.name == "sqlite"
    with op.batch_alter_table("runs", recreate="always" if sqlite else "auto") as batch:
        batch.add_column(sa.Column("stations_sha256", sa.String(length=64), nullable=True))
        batch.add_column(sa.Column("elsewhere", sa.JSON(), nullable=True))
        batch.create_check_constraint("ck_runs_status", STATUS_CHECK)
        batch.create_check_constraint("ck_runs_four_eyes", FOUR_EYES_CHECK)
    op.add_column("users", sa.Column("disabled_at", sa.String(length=30), nullable=True))
    for name in ("db_user", "prev_hash", "hash"):
        size = 200 if name == "db_user" else 64
        op.add_column("events", sa.Column(name, sa.String(length=size), nullable=True))
    op.create_table(
        "history_head",
        sa.Column("id", sa.Integer(), nullable=False),
        sa.Column("last_id", sa.Integer(), nullable=False),
        sa.Column("hash", sa.String(length=64), nullable=False),
        sa.PrimaryKeyConstraint("id"),
    )
    _digest_stations(conn)
    _chain_history(conn, sqlite)
    create_rules(conn)


def _digest_stations(conn) -> None:
    for (run_id,) in conn.execute(sa.text("SELECT id FROM runs")).all():
        rows = conn.execute(
            sa.text("SELECT md_m, inc_deg, azi_deg FROM run_stations WHERE run_id = :r ORDER BY k"),
            {"r": run_id},
        ).all()
        md, inc, azi = zip(*rows, strict=True) if rows else ((), (), ())
        conn.execute(
            sa.text("UPDATE runs SET stations_sha256 = :d WHERE id = :r"),
            {"d": stations_sha256(md, inc, azi), "r": run_id},
        )


def _chain_history(conn, sqlite: bool) -> None:
    """Hash the existing events in order (the append-only triggers are lifted for it)."""
    import json

    if sqlite:
        for kind in ("update", "delete"):
            conn.execute(sa.text(f"DROP TRIGGER events_no_{kind}"))
    else:
        conn.execute(sa.text("ALTER TABLE events DISABLE TRIGGER events_append_only"))
    prev, last = GENESIS, 0
    query = sa.text(
        "SELECT id, time, user_name, action, subject, subject_key, wellbore, details "
        "FROM events ORDER BY id"
    )
    for row in conn.execute(query).all():
        details = json.loads(row[7]) if isinstance(row[7], str) else row[7]
        fields = dict(zip(("time", "user", "action", "subject", "key", "wellbore"), row[1:7],
                          strict=True), details=details, db_user=None)  # fmt: skip
        digest = event_sha256(prev, fields)
        conn.execute(
            sa.text("UPDATE events SET prev_hash = :p, hash = :h WHERE id = :i"),
            {"p": prev, "h": digest, "i": row[0]},
        )
        prev, last = digest, row[0]
    conn.execute(
        sa.text("INSERT INTO history_head (id, last_id, hash) VALUES (1, :l, :h)"),
        {"l": last, "h": prev},
    )
    if sqlite:
        message = "the history is append-only: events are never updated or deleted"
        for kind in ("update", "delete"):
            conn.execute(
                sa.text(
                    f"CREATE TRIGGER events_no_{kind} BEFORE {kind.upper()} ON events "
                    f"BEGIN SELECT RAISE(ABORT, '{message}'); END"
                )
            )
    else:
        conn.execute(sa.text("ALTER TABLE events ENABLE TRIGGER events_append_only"))


def downgrade() -> None:
    raise RuntimeError("revision 0003 is one-way: restore the backup `db upgrade` made")
