"""The Wells tab (docs/ui.md): the field's wells from the survey database (docs/database.md)
in plan and 3-D with their error ellipses, each wellbore's runs with their status and its
definitive program, the approval workflow with the signed-in user, the clearance of a
wellbore against the field (a task), and adding the open job's run to the database.

Handlers take the session, the query or body, and who is signed in (web/auth.py); each
POST's permission is in :data:`POST`. Everything goes through the ``boretrace db``
functions, so the rules (approver not the submitter, a rejection says why, …) and their
messages are the command line's.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from sqlalchemy import select

from ..clearance.scan import Rule
from ..db import workflow
from ..db.errors import DbError
from ..db.offsets import db_clearance
from ..db.program import definitive, program_of
from ..db.runs import Placement, add_job_run, find_wellbore
from ..db.schema import Run, Site, Wellbore
from ..errors import InputError
from ..plot.figures import ellipse_points, every_nth
from ..trajectory.compute import SURFACE, first_station_offset
from ..trajectory.interpolate import arcs
from ..uncertainty.ellipse import horizontal_ellipse
from .auth import Who
from .forms import text
from .paths import safe_name
from .plots import _layout, clearance_figures
from .session import Session
from .tasks import Task

CONFIDENCE = 0.95
GRAY = "rgba(120,120,120,0.7)"


# ---- the field: listing and figures ----


def _run_view(r: Run) -> dict[str, Any]:
    return {
        "id": r.id,
        "status": r.status,
        "job_run": r.job_run_id or "imported",
        "md_top_m": r.md_top_m,
        "md_bottom_m": r.md_bottom_m,
        "stations": r.station_count,
        "model": r.model_name,
        "tool": r.tool_serial,
        "added_by": r.added_by,
        "submitted_by": r.submitted_by,
        "decided_by": r.decided_by,
        "comment": r.decision_comment,
        "comparison": (r.qc.get("comparison") or {}).get("status"),
    }


def _program_view(session, bore: Wellbore) -> dict[str, Any] | None:
    program = program_of(session, bore)
    if program is None:
        return None
    return {
        "revision": program.revision,
        "by": program.created_by,
        "at": program.created_at,
        "legs": [
            {"run": g.run_id, "from_m": g.md_from_m, "to_m": g.md_to_m, "model": g.run.model_name}
            for g in program.legs
        ],
    }


def _trajectory(session, bore: Wellbore, site: Site) -> dict[str, Any]:
    """The definitive survey's stations (east, north, TVD from the site's origin) and their
    95 % horizontal ellipses."""
    d = definitive(session, bore, site)
    s = d.survey
    start = first_station_offset(s, SURFACE) + np.array(
        [bore.well.slot_north_m, bore.well.slot_east_m, 0.0]
    )
    pos = arcs(s.md_m, s.inc_deg, s.azi_deg, start).pos
    return {
        "md": s.md_m,
        "north": pos[:, 0],
        "east": pos[:, 1],
        "tvd": pos[:, 2],
        "ellipses": horizontal_ellipse(d.cov, CONFIDENCE),
        "sigma_td_m": np.sqrt(np.maximum(d.cov[-1, :3], 0.0)).tolist(),
    }


def _traces(name: str, t: dict[str, Any], most: int, colour: str | None) -> tuple[list, list]:
    """Plan and 3-D traces of one wellbore: its path and ``most`` ellipses."""
    line = {"width": 3} | ({"color": colour} if colour else {})
    plan = [{"x": t["east"].tolist(), "y": t["north"].tolist(), "mode": "lines", "name": name,
             "line": line}]  # fmt: skip
    cube = [{"type": "scatter3d", "x": t["east"].tolist(), "y": t["north"].tolist(),
             "z": (-t["tvd"]).tolist(), "mode": "lines", "name": name, "line": line}]  # fmt: skip
    if most:
        e = t["ellipses"]
        for k in every_nth(len(t["md"]), None, most):
            ex, ny = ellipse_points(
                t["east"][k], t["north"][k], e["semi_major_m"][k], e["semi_minor_m"][k],
                e["major_azi_deg"][k],
            )  # fmt: skip
            label = f"{name}: {CONFIDENCE:.0%} ellipse, {t['md'][k]:.0f} m"
            style = {"mode": "lines", "name": label, "showlegend": False,
                     "line": {"color": GRAY, "width": 1}}  # fmt: skip
            plan.append({"x": ex.tolist(), "y": ny.tolist(), **style})
            z = np.full(ex.shape, -t["tvd"][k]).tolist()
            cube.append({"type": "scatter3d", "x": ex.tolist(), "y": ny.tolist(), "z": z, **style})
    return plan, cube


def _figures(plan: list, cube: list, title: str) -> dict[str, Any]:
    return {
        "plan": {
            "data": plan,
            "layout": _layout(f"{title}: plan view", "east (m)", "north (m)",
                              yaxis={"scaleanchor": "x"}),
        },
        "view3d": {
            "data": cube,
            "layout": {
                "title": {"text": f"{title}: 3-D view"},
                "scene": {"xaxis": {"title": {"text": "east (m)"}},
                          "yaxis": {"title": {"text": "north (m)"}},
                          "zaxis": {"title": {"text": "-TVD (m)"}}},
                "margin": {"l": 0, "r": 0, "t": 40, "b": 0},
            },
        },
    }  # fmt: skip


def wells(s: Session, _: dict[str, Any], who: Who | None) -> dict[str, Any]:
    """Every site with its wells, wellbores, runs (with status) and definitive programs,
    and the field's plan and 3-D figures (each definitive survey with its ellipses)."""
    db = s.database()
    sites, notes = [], []
    with db.transaction("the wells") as session:
        for site in session.scalars(select(Site).order_by(Site.name)):
            plan: list = []
            cube: list = []
            wells_out = []
            for well in site.wells:
                bores = []
                for bore in well.wellbores:
                    bores.append(
                        {
                            "name": bore.name,
                            "parent": bore.parent.name if bore.parent else None,
                            "kickoff_m": bore.kickoff_md_m,
                            "hole_m": bore.hole_diameter_m,
                            "runs": [_run_view(r) for r in bore.runs],
                            "program": _program_view(session, bore),
                        }
                    )
                    if bore.definitive_revision is None:
                        continue
                    try:
                        t = _trajectory(session, bore, site)
                    except InputError as exc:  # fails verify, or its model refuses it
                        notes.append(f"{bore.name}: {exc.message}")
                        continue
                    p, c = _traces(bore.name, t, 6, None)
                    plan += p
                    cube += c
                wells_out.append({"name": well.name, "slot": [well.slot_north_m,
                                  well.slot_east_m], "wellbores": bores})  # fmt: skip
            sites.append(
                {
                    "name": site.name,
                    "location": [site.latitude_deg, site.longitude_deg, site.height_m],
                    "wells": wells_out,
                    "figures": _figures(plan, cube, site.name) if plan else {},
                }
            )
    return {
        "sites": sites,
        "notes": notes,
        "user": who.view() if who else None,
        "database": _shown(db.url),
    }


def wellbore(s: Session, query: dict[str, Any], _: Who | None) -> dict[str, Any]:
    """One wellbore's definitive survey in plan and 3-D with its ellipses (the other
    wellbores of its site thin, for context), its legs and 1σ at TD."""
    name = text(query, "name")
    db = s.database()
    with db.transaction(f"wellbore {name}") as session:
        bore = find_wellbore(session, name, "name")
        site = bore.well.site
        t = _trajectory(session, bore, site)
        plan, cube = _traces(bore.name, t, 12, "#1f3b57")
        for other in session.scalars(
            select(Wellbore).where(Wellbore.id != bore.id, Wellbore.definitive_revision.isnot(None))
        ):
            if other.well.site_id != site.id:
                continue
            try:
                p, c = _traces(other.name, _trajectory(session, other, site), 0, GRAY)
            except DbError:
                continue
            plan += p
            cube += c
        return {
            "name": bore.name,
            "program": _program_view(session, bore),
            "stations": len(t["md"]),
            "td_m": float(t["md"][-1]),
            "sigma_td_nev_m": t["sigma_td_m"],
            "figures": _figures(plan, cube, bore.name),
        }


def _shown(url: str) -> str:
    from ..db.engine import shown

    return shown(url)


# ---- the workflow ----


def _comment(body: dict[str, Any]) -> str | None:
    comment = body.get("comment")
    if comment is None or comment == "":
        return None
    if not isinstance(comment, str) or len(comment) > 2000:
        raise InputError("a comment is text of at most 2000 characters", field="comment")
    return comment


def _run_ref(body: dict[str, Any]) -> str:
    ref = body.get("run")
    if isinstance(ref, int) and not isinstance(ref, bool):
        ref = str(ref)
    if not isinstance(ref, str) or not ref.strip() or len(ref) > 200:
        raise InputError("choose a run", field="run")
    return ref.strip()


def _step(action: str) -> Callable[[Session, dict[str, Any], Who], dict[str, Any]]:
    def handler(s: Session, body: dict[str, Any], who: Who) -> dict[str, Any]:
        run = getattr(workflow, action)(s.database(), _run_ref(body), who.user, _comment(body))
        return {"run": run.id, "status": run.status,
                "message": f"run {run.id} {run.status} by {who.user}"}  # fmt: skip

    handler.__doc__ = f"{action.capitalize()} a run as the signed-in user (db.workflow)."
    return handler


def add_run(s: Session, body: dict[str, Any], who: Who) -> dict[str, Any]:
    """Add a processed run of the open job to the database as a draft (db add-run)."""
    folder = s.job_dir()
    rid = safe_name(text(body, "run"), "run")
    site = body.get("site") or None
    if site is not None:
        site = safe_name(str(site), "site")
    number = add_job_run(s.database(), folder, rid, who.user, Placement(site=site))
    return {"run": number, "message": f"added run {number} (draft) from {rid}"}


# ---- clearance ----


def _clearance_dir(s: Session, reference: str) -> Path:
    """Where the clearance of ``reference`` is written: clearance/<name>/ in the work
    folder (characters other than letters, digits, ``_ . -`` replaced)."""
    return s.workdir / "clearance" / (re.sub(r"[^\w.-]", "_", reference).lstrip(".") or "_")


def clearance(s: Session, body: dict[str, Any], who: Who) -> dict[str, Any]:
    """The clearance of a wellbore's definitive survey against the other definitive
    surveys of its site (db clearance), as a task; its figures then come from
    GET /api/db/clearance."""
    reference = text(body, "reference")
    rule_name = body.get("rule", "iscwsa")
    if rule_name not in ("iscwsa", "mahalanobis"):
        raise InputError("choose iscwsa or mahalanobis", field="rule")
    db = s.database()
    folder = _clearance_dir(s, reference)

    def work(task: Task) -> dict[str, Any]:
        folder.mkdir(parents=True, exist_ok=True)
        lines: list[str] = []
        task.progress("scanning the offsets", 0, 1)
        try:
            db_clearance(
                db,
                reference,
                None,
                Rule(rule_name, 3.5, 0.3, 0.5),
                (1.5, 1.0),
                False,
                folder / "clearance.csv",
                folder / "clearance.csv.meta.json",
                None,
                echo=lines.append,
                warn=lambda line: lines.append(f"warning: {line}"),
            )
        except DbError as exc:
            raise InputError(exc.message) from None
        lines = [line.split("; wrote ")[0] for line in lines]  # no server paths on the page
        task.progress("done", 1, 1)
        message = f"clearance of {reference} against the field ({rule_name} rule)"
        return {"reference": reference, "lines": lines, "message": message}

    return s.tasks.start("clearance", work).as_dict()


def clearance_view(s: Session, query: dict[str, Any], _: Who | None) -> dict[str, Any]:
    """The last clearance of a wellbore: the ladder, travelling cylinder and spider."""
    reference = text(query, "reference")
    folder = _clearance_dir(s, reference)
    figures = clearance_figures(folder)
    if not figures:
        raise InputError(f"no clearance of {reference} yet: run one", field="reference")
    return {"reference": reference, "figures": figures}


# ---- users (admin) ----


def users(s: Session, _: dict[str, Any], who: Who | None) -> dict[str, Any]:
    """The users of the sign-in (admin only)."""
    if who is not None:
        who.require("admin")
    from ..db.users import list_users

    return {"users": [{"name": a.name, "role": a.role, "can_sign_in": a.can_sign_in,
                       "since": a.created_at} for a in list_users(s.database())]}  # fmt: skip


def add_user(s: Session, body: dict[str, Any], who: Who) -> dict[str, Any]:
    """Let a user sign in with a role and a password (db user add; --replace with
    ``replace``)."""
    from ..db.users import add_user as add

    name = text(body, "user")
    password = body.get("password")
    if not isinstance(password, str):
        raise InputError("give a password", field="password")
    account = add(s.database(), name, str(body.get("role", "")), password, who.user,
                  bool(body.get("replace")))  # fmt: skip
    return {"message": f"user {account.name} can sign in as {account.role}"}


def _plain(handler: Callable[..., dict[str, Any]]) -> Callable[..., dict[str, Any]]:
    """The database's refusals in the page's words: the message alone, without the
    command line's option (``--user``) or the database file as its source."""

    @functools.wraps(handler)
    def wrapped(*args: Any) -> dict[str, Any]:
        try:
            return handler(*args)
        except DbError as exc:
            raise InputError(exc.message) from None

    return wrapped


GetHandler = Callable[[Session, dict[str, Any], Who | None], dict[str, Any]]
PostHandler = Callable[[Session, dict[str, Any], Who], dict[str, Any]]

GET: dict[str, GetHandler] = {
    "/api/wells": _plain(wells),
    "/api/wellbore": _plain(wellbore),
    "/api/db/clearance": _plain(clearance_view),
    "/api/users": _plain(users),
}
POST: dict[str, tuple[str | None, PostHandler]] = {
    "/api/run/submit": ("survey", _plain(_step("submit"))),
    "/api/run/approve": ("review", _plain(_step("approve"))),
    "/api/run/reject": ("review", _plain(_step("reject"))),
    "/api/db/add-run": ("survey", _plain(add_run)),
    "/api/db/clearance": (None, _plain(clearance)),
    "/api/users/add": ("admin", _plain(add_user)),
}
"""Each action with the permission it needs (web/auth.py; None: any signed-in user)."""
