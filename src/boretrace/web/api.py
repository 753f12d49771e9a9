"""The JSON API: each handler checks its input and calls the function the command line
uses. A handler takes the session and the request (query or JSON body) and returns a
JSON-able dict; bad input is an InputError (HTTP 400 with its message)."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from serial.tools import list_ports

from .. import calibration
from ..calfile import model_to_dict, read_calibration
from ..calibration.data import rotation_data, six_position_data
from ..calibration.report import write_report
from ..device.client import Client, LinkError
from ..device.messages import CONFIG_REASON, Config
from ..device.plan import describe, make_plan
from ..earth import Site
from ..errors import InputError
from ..fileio import write_json, write_text
from ..job.audit import append_audit
from ..job.depth import add_depth
from ..job.download import clock_check
from ..job.folder import CAL_FILE, RECORDS_FILE, copy_in, init_job, read_job, update_job
from ..job.process import process_job
from ..job.records import export_records, read_records, record_columns
from ..tables import ROTATION, SIX_POSITION, format_time, read_table
from .forms import config_from_form, number, text
from .paths import safe_name
from .plots import run_view
from .session import Session

Handler = Callable[[Session, dict[str, Any]], dict[str, Any]]
NOMINAL_CAPACITY = 1024  # records of the paper's 64 KiB memory, until a tool is connected
MAX_UPLOAD_CHARS = 20_000_000


def _iso(t: float) -> str:
    return format_time(datetime.fromtimestamp(t, UTC))


# ---- the tool ----


def state(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    return s.state()


def demo(s: Session, body: dict[str, Any]) -> dict[str, Any]:
    s.set_demo(bool(body.get("on")))
    return s.state()


def ports(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    """Serial ports (and the simulator's), each asked for INFO unless it is ours."""
    names = [p.device for p in list_ports.comports()]
    if s.demo is not None:
        names.append(s.demo.port)
    out = []
    for name in names:
        entry = {"port": name, "tool": None, "connected": name == s.port}
        if name != s.port:
            try:
                with Client(name, timeout_s=0.3, retries=1) as c:
                    i = c.info()
                entry["tool"] = f"boretrace tool, serial {i.serial}, firmware {i.firmware}"
            except (LinkError, OSError):
                pass
        out.append(entry)
    return {"ports": out}


def connect(s: Session, body: dict[str, Any]) -> dict[str, Any]:
    s.connect(text(body, "port"))
    return info(s, body)


def info(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    with s.device() as c:
        i = c.info()
        tool, valid = c.get_time()
    return {
        "port": s.port,
        "info": dataclasses.asdict(i),
        "tool_time": _iso(tool) if valid else None,
    }


def defaults(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    """The form's starting values: the demo's schedule, or a short continuous one."""
    now = s.pc_now()
    cfg = (
        s.demo.config()
        if s.demo is not None
        else Config("continuous", int(now) + 900, 300, 10, (), 0.0, 0.0, 0.0)
    )
    return {
        "mode": cfg.mode,
        "latitude": cfg.latitude_deg,
        "longitude": cfg.longitude_deg,
        "altitude": cfg.altitude_m,
        "first_time": _iso(cfg.first_time),
        "interval_s": cfg.interval_s,
        "count": cfg.count,
        "warmup_s": cfg.warmup_s,
        "averaging_s": cfg.averaging_s,
        "battery_wh": 40.0,
        "pc_time": _iso(now),
    }


def _plan(s: Session, cfg: Config, now: int, battery_wh: float) -> dict[str, Any]:
    if s.client is not None:
        with s.device() as c:
            i = c.info()
        capacity, records, note = i.capacity, i.records, ""
    else:
        capacity, records = NOMINAL_CAPACITY, 0
        note = "storage against the paper's 64 KiB memory: connect for the tool's own"
    plan = make_plan(cfg, now, capacity, records, battery_wh)
    return {
        "lines": describe(plan, _iso) + ([note] if note else []),
        "times": [_iso(t) for t in plan.times],
        "energy_wh": plan.energy_j / 3600,
        "battery_wh": plan.battery_j / 3600,
        "records_free": plan.records_free,
        "warnings": plan.warnings,
        "ok": plan.ok,
    }


def check(s: Session, body: dict[str, Any]) -> dict[str, Any]:
    """The firmware's verdict on the form (Config.problem) and the plan, as the user types."""
    cfg = config_from_form(body)
    battery = number(body, "battery_wh", lo=0.1, hi=10000)
    now = int(s.pc_now())
    reason = cfg.problem(now)
    if reason:
        return {"ok": False, "reason": f"the tool would refuse this: {CONFIG_REASON[reason]}"}
    return {"ok": True, "reason": "", "plan": _plan(s, cfg, now, battery)}


def save(s: Session, body: dict[str, Any]) -> dict[str, Any]:
    """Send the PC's time, then the configuration; record both in the open job."""
    cfg = config_from_form(body)
    battery = number(body, "battery_wh", lo=0.1, hi=10000)
    now = int(s.pc_now())
    reason = cfg.problem(now)
    if reason:
        raise InputError(f"the tool would refuse this: {CONFIG_REASON[reason]}", field="mode")
    with s.device() as c:
        c.set_time(now)
        c.set_config(cfg)
        if s.job_name is not None:
            clock_check(c, s.job_dir(), s.pc_now)
            update_job(s.job_dir(), settings=dataclasses.asdict(cfg))
    return {"message": f"saved; the tool clock was set to {_iso(now)}"} | {
        "plan": _plan(s, cfg, now, battery)
    }


def arm(s: Session, body: dict[str, Any]) -> dict[str, Any]:
    """Arm the configured schedule (refused while the plan has warnings, unless forced)."""
    battery = number(body, "battery_wh", lo=0.1, hi=10000)
    with s.device() as c:
        cfg, i = c.get_config(), c.info()
        now, _ = c.get_time()
        plan = make_plan(cfg, now, i.capacity, i.records, battery)
        if not plan.ok and not body.get("force"):
            raise InputError("not armed: " + "; ".join(plan.warnings), field="force")
        first = c.arm()
    if s.demo is not None:
        s.demo.run()
    return {"message": f"armed; first measurement {_iso(first)}"}


def disarm(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    with s.device() as c:
        c.disarm()
    return {"message": "disarmed (records are kept)"}


def status(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    with s.device() as c:
        st = c.status()
    if s.demo is not None and st.state in ("done", "full"):
        s.demo.finish()
    out = dataclasses.asdict(st)
    out["next_due"] = _iso(st.next_due) if st.next_due else None
    return out


def erase(s: Session, body: dict[str, Any]) -> dict[str, Any]:
    """Erase the tool's records: the page must send ``confirm: "erase"``."""
    if body.get("confirm") != "erase":
        raise InputError("erasing needs the confirmation (download first!)", field="confirm")
    with s.device() as c:
        epoch = c.erase()
    return {"message": f"erased; the log is empty (epoch {epoch})"}


# ---- read data ----


def download(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    s.start_download(s.demo.finish if s.demo is not None else lambda: None)
    return dataclasses.asdict(s.download)


def progress(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    return dataclasses.asdict(s.download)


def records(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    """The downloaded records as table columns."""
    raw = read_job(s.job_dir()).file(RECORDS_FILE)
    if not raw.exists():
        return {"columns": {}, "count": 0}
    recs = read_records(raw)
    return {"columns": record_columns(recs), "count": len(recs)}


def export(s: Session, body: dict[str, Any]) -> dict[str, Any]:
    """The records as TXT (the paper's layout) or CSV, into JOB/exports/."""
    fmt = body.get("format")
    if fmt not in ("txt", "csv"):
        raise InputError("choose txt or csv", field="format")
    rel = f"exports/records.{fmt}"
    n = export_records(s.job_dir(), s.job_dir() / rel, fmt)
    return {"message": f"wrote {n} records", "path": rel}


# ---- calibration ----


def _upload(s: Session, body: dict[str, Any], key: str, name: str) -> Path:
    content = body.get(key)
    if not isinstance(content, str) or not content.strip():
        raise InputError("choose the file to load", field=key)
    if len(content) > MAX_UPLOAD_CHARS:
        raise InputError("the file is too large", field=key)
    path = s.uploads_dir / name
    write_text(path, content)
    return path


def calibrate(s: Session, body: dict[str, Any]) -> dict[str, Any]:
    """Calibrate from the uploaded six-position and rotation tables at the given site."""
    six_path = _upload(s, body, "six_position", "six_position.csv")
    rot_path = _upload(s, body, "rotation", "rotation.csv")
    try:
        site = Site(number(body, "latitude", lo=-90, hi=90), number(body, "height"))
    except ValueError as exc:
        raise InputError(str(exc), field="latitude") from None
    six = six_position_data(read_table(six_path, SIX_POSITION))
    rot = rotation_data(read_table(rot_path, ROTATION))
    cal = calibration.calibrate(six, rot, site)
    inputs = {"six_position": str(six_path), "rotation": str(rot_path)}
    folder = s.calibration_dir
    write_report(cal, folder / "report", inputs)
    write_json(folder / "cal.json", calibration.document(cal, inputs))
    return calibration_view(s, {})


def calibration_view(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    """The prepared calibration: status, checks, coefficients, residual plots."""
    path = s.calibration_dir / "cal.json"
    if not path.exists():
        return {"ready": False}
    model, doc = read_calibration(path)
    return {
        "ready": True,
        "status": doc.get("status"),
        "checks": doc.get("checks", []),
        "coefficients": model_to_dict(model),
        "plots": ["report/residuals.png", "report/closure.png"],
    }


def save_calibration(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    """Copy the prepared cal.json into the open job (audited)."""
    source = s.calibration_dir / "cal.json"
    if not source.exists():
        raise InputError("calibrate first")
    job = s.job_dir()
    copy_in(source, job / CAL_FILE)
    append_audit(job, "ui calibration", [source], [job / CAL_FILE], {})
    return {"message": f"saved {CAL_FILE} into job {s.job_name}"}


# ---- job ----


def jobs(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    found = sorted(p.parent.name for p in s.jobs_dir.glob("*/job.json"))
    return {"jobs": found, "open": s.job_name}


def create_job(s: Session, body: dict[str, Any]) -> dict[str, Any]:
    """A new job from the prepared calibration and the site."""
    name = safe_name(text(body, "name"), "name")
    cal = s.calibration_dir / "cal.json"
    if not cal.exists():
        raise InputError("calibrate first (Calibration page): a job needs its calibration")
    init_job(
        s.jobs_dir / name,
        cal,
        text(body, "well"),
        number(body, "latitude"),
        number(body, "longitude"),
        number(body, "altitude"),
    )
    s.job_name = name
    return job(s, {})


def open_job(s: Session, body: dict[str, Any]) -> dict[str, Any]:
    s.open_job(text(body, "name"))
    return job(s, {})


def job(s: Session, _: dict[str, Any]) -> dict[str, Any]:
    """The open job: set-up, what it has, its processing runs."""
    folder = s.job_dir()
    j = read_job(folder)
    runs = sorted(p.name for p in (folder / "runs").glob("*") if (p / "run.json").exists())
    return {
        "name": s.job_name,
        "well": j.well,
        "site": [j.latitude_deg, j.longitude_deg, j.height_m],
        "has_records": j.file(RECORDS_FILE).exists(),
        "has_depth": (folder / "depth" / "depth_log.csv").exists(),
        "clock_checks": len(j.clock_checks),
        "runs": runs,
    }


def depth(s: Session, body: dict[str, Any]) -> dict[str, Any]:
    """Check the uploaded winch depth log and copy it into the job."""
    path = _upload(s, body, "depth_log", "depth_log.csv")
    target = add_depth(s.job_dir(), path, replace=bool(body.get("replace")))
    return {"message": f"added {target.relative_to(s.job_dir()).as_posix()}"}


def process(s: Session, body: dict[str, Any]) -> dict[str, Any]:
    leg = body.get("leg", "in")
    result = process_job(s.job_dir(), leg=leg)
    return {
        "run": result.run_id,
        "message": f"processed run {result.run_id}: {len(result.survey.md_m)} stations; "
        f"in/out comparison {result.comparison['status']}",
    }


def run(s: Session, query: dict[str, Any]) -> dict[str, Any]:
    """One processing run: station table, plots, exports, report."""
    rid = safe_name(text(query, "id"), "id")
    folder = s.job_dir() / "runs" / rid
    if not (folder / "run.json").exists():
        raise InputError(f"there is no run {rid!r}", field="id")
    return run_view(folder, f"runs/{rid}")


GET: dict[str, Handler] = {
    "/api/state": state,
    "/api/ports": ports,
    "/api/info": info,
    "/api/defaults": defaults,
    "/api/status": status,
    "/api/download": progress,
    "/api/records": records,
    "/api/calibration": calibration_view,
    "/api/jobs": jobs,
    "/api/job": job,
    "/api/run": run,
}
POST: dict[str, Handler] = {
    "/api/demo": demo,
    "/api/connect": connect,
    "/api/check": check,
    "/api/save": save,
    "/api/arm": arm,
    "/api/disarm": disarm,
    "/api/erase": erase,
    "/api/download": download,
    "/api/export": export,
    "/api/calibrate": calibrate,
    "/api/calibration/save": save_calibration,
    "/api/job/create": create_job,
    "/api/job/open": open_job,
    "/api/job/depth": depth,
    "/api/process": process,
}
