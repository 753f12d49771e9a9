"""``db verify``: what the database holds against its own evidence.

- every run's stations against its stations digest (and that they are a survey);
- the history's hash chain: each event's hash recomputed from its fields and the hash
  before it, the chain's head (a cut tail shows);
- the runs against their history: the status, submitter and decider each run's last
  workflow event leaves (add, submit, approve, reject, import run), the four-eyes rule,
  and the stations digest its approval recorded;
- the programs against their history: each program's legs as its event recorded them,
  and each wellbore's definitive revision.

Someone who can write the database file (SQLite) or owns the PostgreSQL schema can
change rows and drop triggers; this is how it shows.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sqlalchemy import select

from .digests import GENESIS, event_sha256, stations_sha256
from .engine import Database
from .history import event_fields
from .runs import model_problem, station_arrays, station_problem
from .schema import Event, HistoryHead, Program, Run, Wellbore

ADDED = ("add-run", "add-survey")
MD_TOL_M = 1e-9


@dataclass
class Verification:
    """What ``db verify`` found: counts checked and one line per problem."""

    runs: int = 0
    events: int = 0
    programs: int = 0
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems


def verify(db: Database) -> Verification:
    """Check the whole database (one read transaction)."""
    found = Verification()
    with db.transaction("verify") as session:
        events = list(session.scalars(select(Event).order_by(Event.id)))
        found.events = len(events)
        _chain(session, events, found.problems)
        runs = list(session.scalars(select(Run).order_by(Run.id)))
        found.runs = len(runs)
        for run in runs:
            found.problems.extend(run_problems(session, run))
        _runs_against_history(runs, events, found.problems)
        found.programs = _programs_against_history(session, events, found.problems)
    return found


def run_problems(session, run: Run) -> list[str]:
    """What is wrong with one run's stations (empty: nothing)."""
    md, inc, azi = station_arrays(session, run.id)
    label = f"run {run.id} ({run.wellbore.name})"
    problems = []
    if stations_sha256(md, inc, azi) != run.stations_sha256:
        problems.append(f"{label}: its stations do not match its digest")
    problem = model_problem(run.model_text, run.model_sha256)
    if problem is not None:
        problems.append(f"{label}: {problem}")
    problem = station_problem(md, inc, azi)
    if problem is not None:
        problems.append(f"{label}: {problem}")
    elif (len(md), float(md[0]), float(md[-1])) != (
        run.station_count,
        run.md_top_m,
        run.md_bottom_m,
    ):
        problems.append(f"{label}: its station count or MD range differs from its stations")
    return problems


def _chain(session, events: list[Event], problems: list[str]) -> None:
    prev = GENESIS
    for e in events:
        if e.prev_hash != prev:
            problems.append(
                f"history event {e.id} ({e.action} by {e.user_name}): the chain is broken "
                "before it (an event was removed or changed)"
            )
        prev = e.hash or ""
    _unsealed(events, problems)
    head = session.get(HistoryHead, 1)
    last = events[-1].id if events else 0
    if head is None or head.hash != prev or head.last_id != last:
        problems.append(
            "history: the chain does not end where its head says (events were removed "
            "from its end, or the head was changed)"
        )


def _expected_runs(events: list[Event]) -> dict[str, dict]:
    """Each run's status, users and approved digest as its workflow events leave them."""
    expected: dict[str, dict] = {}
    for e in events:
        if e.subject != "run" or e.subject_key is None:
            continue
        state = expected.setdefault(e.subject_key, {})
        if e.action in ADDED:
            state.update(status="draft", added_by=e.user_name, submitted_by=None, decided_by=None)
        elif e.action == "submit":
            state.update(status="submitted", submitted_by=e.user_name, decided_by=None)
        elif e.action in ("approve", "reject"):
            state.update(status=e.details.get("status"), decided_by=e.user_name)
            if e.action == "approve":
                state["stations_sha256"] = e.details.get("stations_sha256")
        elif e.action == "import run":
            state.update(status=e.details.get("status"), submitted_by=None, decided_by=None,
                         stations_sha256=e.details.get("stations_sha256"))  # fmt: skip
    return expected


def _run_against(run: Run, state: dict | None, problems: list[str]) -> None:
    label = f"run {run.id} ({run.wellbore.name})"
    if state is None:
        problems.append(f"{label}: no history event added it")
        return
    for key in ("status", "submitted_by", "decided_by", "added_by"):
        if key in state and getattr(run, key) != state[key]:
            problems.append(
                f"{label}: its {key.replace('_', ' ')} is {getattr(run, key)!r}, its "
                f"history says {state[key]!r}"
            )
    if run.status == "approved" and run.decided_by in (run.submitted_by, run.added_by):
        problems.append(f"{label}: approved by {run.decided_by}, its own author or submitter")
    sealed = state.get("stations_sha256")
    if sealed is not None and sealed != run.stations_sha256:
        problems.append(f"{label}: its digest differs from the one its approval recorded")


def _runs_against_history(runs: list[Run], events: list[Event], problems: list[str]) -> None:
    expected = _expected_runs(events)
    for run in runs:
        _run_against(run, expected.get(run.uid), problems)


def _recorded_programs(events: list[Event]) -> tuple[dict[tuple[str, int], list], dict[str, int]]:
    """Each program's legs as its event recorded them, and each wellbore's definitive
    revision as the history leaves it."""
    recorded: dict[tuple[str, int], list] = {}
    definitive: dict[str, int] = {}
    for e in events:
        if e.action in ("program", "import program") and e.wellbore is not None:
            revision = e.details.get("revision")
            recorded[(e.wellbore, revision)] = e.details.get("legs", [])
            if e.details.get("definitive", True):
                definitive[e.wellbore] = revision
    return recorded, definitive


def _program_against(p: Program, recorded: dict[tuple[str, int], list], problems: list[str]):
    name = p.wellbore.name
    legs = recorded.get((name, p.revision))
    label = f"program {name} revision {p.revision}"
    if legs is None:
        problems.append(f"{label}: no history event made it")
        return
    now = [(g.run.uid, g.md_from_m, g.md_to_m, [g.tie_md_m, g.tie_inc_deg, g.tie_azi_deg])
           for g in p.legs]  # fmt: skip
    then = [(g["run_uid"], g["md_from_m"], g["md_to_m"], g["tie_on"]) for g in legs]
    if now != then:
        problems.append(f"{label}: its legs differ from those its history recorded")


def _definitive_against(bore: Wellbore, definitive: dict[str, int], problems: list[str]) -> None:
    if bore.definitive_revision != definitive.get(bore.name):
        problems.append(
            f"wellbore {bore.name}: its definitive revision is {bore.definitive_revision}, "
            f"its history says {definitive.get(bore.name)}"
        )


def _unsealed(events: list[Event], problems: list[str]) -> None:
    """Events whose content no longer matches their own hash (the chain itself is walked
    only by :func:`verify`)."""
    for e in events:
        if e.hash != event_sha256(e.prev_hash or "", event_fields(e)):
            problems.append(
                f"history event {e.id} ({e.action} by {e.user_name}): its content does not "
                "match its hash (changed after it was written)"
            )


def wellbore_problems(
    session, bore: Wellbore, runs: list[Run], program: Program | None
) -> list[str]:
    """What ``db verify`` says of ``runs`` of ``bore`` and its ``program`` against the
    wellbore's own history (one indexed query: what ``db definitive``, ``db program`` and
    the Wells page check before they use them; the stations are checked as they are read,
    :func:`.runs.verified_stations`)."""
    events = list(
        session.scalars(select(Event).where(Event.wellbore == bore.name).order_by(Event.id))
    )
    problems: list[str] = []
    _unsealed(events, problems)
    expected = _expected_runs(events)
    for run in runs:
        _run_against(run, expected.get(run.uid), problems)
    if program is not None:
        recorded, definitive = _recorded_programs(events)
        _program_against(program, recorded, problems)
        _definitive_against(bore, definitive, problems)
    return problems


def _programs_against_history(session, events: list[Event], problems: list[str]) -> int:
    recorded, definitive = _recorded_programs(events)
    programs = list(session.scalars(select(Program)))
    for p in programs:
        _program_against(p, recorded, problems)
    for bore in session.scalars(select(Wellbore)):
        _definitive_against(bore, definitive, problems)
    return len(programs)
