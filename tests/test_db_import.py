"""``db import`` of a crafted or tampered field export, on SQLite and PostgreSQL: each
refused with exit status 2, one line naming what and where, nothing written, the target
database unchanged; and what it keeps of an approval made elsewhere."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
from click.testing import CliRunner
from db_jobs import WELL

from boretrace.cli import main
from boretrace.db import field, workflow
from boretrace.db.engine import open_database
from boretrace.db.errors import DbError
from boretrace.db.program import LegSpec, set_program
from boretrace.db.runs import Placement, add_job_run, add_survey_run, find_run
from boretrace.db.verify import verify


@pytest.fixture(scope="module")
def exported(tmp_path_factory, db_jobs):
    """A field export: WELL approved and definitive, a sidetrack-free offset approved and
    definitive, a second WELL run submitted only."""
    path = tmp_path_factory.mktemp("export") / "source.db"
    db = open_database(path, create=True)
    one = add_job_run(db, db_jobs.job, db_jobs.run_in, "ann")
    workflow.submit(db, str(one), "ann")
    workflow.approve(db, str(one), "bob")
    set_program(db, WELL, [LegSpec(str(one))], "bob")
    name, survey = next(iter(db_jobs.offsets.items()))
    off = add_survey_run(db, survey, name, None, "GYRO-NS", "ann", Placement(slot=(20.0, 5.0)))
    workflow.submit(db, str(off), "ann")
    workflow.approve(db, str(off), "carl")
    set_program(db, name, [LegSpec(str(off))], "carl")
    two = add_job_run(db, db_jobs.job, db_jobs.run_out, "ann")
    workflow.submit(db, str(two), "ann")
    doc = field.export_field(db)
    db.close()
    return doc


@pytest.fixture
def target(app_db):
    """The target: a database holding another site already (so "unchanged" means
    something)."""
    from boretrace.db.sites import set_site
    from boretrace.db.users import bootstrap_admin

    db, _ = app_db
    set_site(db, "other field", "dan", latitude_deg=10.0, longitude_deg=10.0, height_m=0.0)
    assert bootstrap_admin(db, "dan")
    return db


def snapshot(db) -> dict:
    """Every table's rows (the target must be unchanged by a refused import)."""
    from sqlalchemy import inspect, text

    with db.transaction() as s:
        tables = sorted(inspect(s.connection()).get_table_names())
        return {t: sorted(map(repr, s.execute(text(f"SELECT * FROM {t}")).all())) for t in tables}


def _run(doc, uid):
    return next(r for r in doc["runs"] if r["uid"] == uid)


def tamper_self_approval(doc):
    r = next(r for r in doc["runs"] if r["status"] == "approved")
    r["decided_by"] = r["submitted_by"]
    return "approved by ann, its own submitter: not an approval", "runs/0"


def tamper_station(doc):
    doc["runs"][0]["stations"][3][1] += 1.0
    return "its stations do not match its stations_sha256", "runs/0/stations"


def tamper_swapped_md(doc):
    st = doc["runs"][0]["stations"]
    st[4][0], st[5][0] = st[5][0], st[4][0]
    return "does not increase", "runs/0/stations"


def tamper_huge_md(doc):
    doc["runs"][0]["stations"][-1][0] = 1e308
    return "MD 1e+308 is outside 0 to 20000", "runs/0/stations"


def tamper_model_text(doc):
    r = next(r for r in doc["runs"] if r["status"] == "approved")
    r["model_text"] = r["model_text"].replace("name:", "name:  ", 1)
    k = doc["runs"].index(r)
    return "its model text does not match its model SHA-256", f"runs/{k}/model_text"


def tamper_beyond_the_model(doc):
    """A definitive run's last station at 95° (GYRO-NS holds 0 to 89°), its digest
    recomputed to match: the covariance would refuse it, so the import does."""
    from boretrace.db.digests import stations_sha256

    k, r = next((k, _run(doc, p["legs"][0]["run"])) for k, p in enumerate(doc["programs"])
                if _run(doc, p["legs"][0]["run"])["model_name"] == "GYRO-NS")  # fmt: skip
    r["stations"][-1][1] = 95.0
    r["stations_sha256"] = stations_sha256(*np.array(r["stations"]).T)
    return "inclination 95 deg is outside the 0-89 deg range of model GYRO-NS", f"programs/{k}"


def tamper_draft_program(doc):
    draft = next(r for r in doc["runs"] if r["status"] == "submitted")
    doc["programs"][0]["legs"][0]["run"] = draft["uid"]
    return "is draft: a program uses approved runs only", "programs/0"


def tamper_definitive_revision(doc):
    doc["wellbores"][0]["definitive_revision"] = 7
    return "definitive revision 7 names no program in the file", "wellbores/0/definitive_revision"


def tamper_foreign_history(doc):
    doc["history"].append({"time": "2019-01-01T00:00:00.000Z", "user": "bob",
                           "action": "approve", "subject": "run", "key": "x" * 32,
                           "wellbore": "SOMEONE-ELSES", "details": {}})  # fmt: skip
    return "brings history only for the site, wells and wellbores it creates", "history/"


def tamper_parent_cycle(doc):
    a, b = doc["wellbores"][0], doc["wellbores"][1]
    a["parent"], b["parent"] = b["name"], a["name"]
    a["kickoff_md_m"] = b["kickoff_md_m"] = 100.0
    return "the wellbores' parents form a cycle", "wellbores"


def tamper_supersedes_cycle(doc):
    a, b = doc["runs"][0], doc["runs"][2]
    a["supersedes"], b["supersedes"] = b["uid"], a["uid"]
    return "the runs' supersedes form a cycle", "runs"


def tamper_control_name(doc):
    doc["wells"][0]["name"] = "GT\x1b[2J7"
    return "does not match", "wells/0/name"


def tamper_bidi_name(doc):
    doc["wellbores"][0]["name"] = "GT\u202e7"  # a right-to-left override
    return "is not a 'boretrace-name'", "wellbores/0/name"


def tamper_long_text(doc):
    doc["site"]["crs"] = "EPSG:" + "9" * 96  # PostgreSQL's column holds 100
    return "101 characters, at most 100", "site/crs"


def tamper_long_name(doc):
    doc["site"]["name"] = "x" * 5000
    return "is too long", "site/name"


def tamper_nul_name(doc):
    doc["wellbores"][0]["name"] = "GT\x007"
    return "does not match", "wellbores/0/name"


def tamper_unknown_version(doc):
    doc["version"] = 9
    return "newer than this boretrace reads", "version"


def tamper_station_not_a_number(doc):
    doc["runs"][1]["stations"][2][2] = "north"
    return "a station is [MD m, inclination deg, azimuth deg]", "runs/1/stations/2"


TAMPERING = [tamper_self_approval, tamper_station, tamper_swapped_md, tamper_huge_md,
             tamper_model_text, tamper_beyond_the_model, tamper_draft_program,
             tamper_definitive_revision, tamper_foreign_history, tamper_parent_cycle,
             tamper_supersedes_cycle, tamper_control_name, tamper_bidi_name,
             tamper_long_text, tamper_long_name, tamper_nul_name, tamper_unknown_version,
             tamper_station_not_a_number]  # fmt: skip


@pytest.mark.parametrize("tamper", TAMPERING, ids=lambda f: f.__name__)
def test_a_tampered_export_is_refused_and_the_target_is_unchanged(
    exported, target, tamper, tmp_path
):
    doc = copy.deepcopy(exported)
    message, where = tamper(doc)
    path = tmp_path / "field.json"
    path.write_text(json.dumps(doc))
    before = snapshot(target)
    result = CliRunner().invoke(
        main, ["db", "import", str(path), "--db", target.url, "--user", "dan"]
    )
    assert result.exit_code == 2, result.output
    errors = [line for line in result.output.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "Traceback" not in result.output, result.output
    assert message in errors[0] and str(path) in errors[0] and where in errors[0], errors[0]
    assert snapshot(target) == before


def test_an_approval_made_elsewhere_is_kept_as_imported(exported, target):
    counts = field.import_field(target, copy.deepcopy(exported), "dan", "f.json")
    assert counts["runs"] == 3 and counts["programs"] == 2
    submitted = next(r for r in exported["runs"] if r["status"] == "submitted")
    with target.transaction() as s:
        runs = {r["uid"]: find_run(s, r["uid"]) for r in exported["runs"]}
        states = {uid: (r.status, r.decided_by, (r.elsewhere or {}).get("approved_by"))
                  for uid, r in runs.items()}  # fmt: skip
    assert sorted(states.values(), key=str) == sorted(
        [("imported", None, "bob"), ("imported", None, "carl"), ("draft", None, None)], key=str
    )
    assert runs[submitted["uid"]].status == "draft"
    assert verify(target).ok
    # an imported run is final: no local workflow over it
    uid = next(u for u, v in states.items() if v[0] == "imported")
    with pytest.raises(DbError, match="only a draft or rejected run is submitted"):
        workflow.submit(target, uid, "ann")
    # the draft goes through this database's workflow
    workflow.submit(target, submitted["uid"], "ann")
    assert workflow.approve(target, submitted["uid"], "bob").status == "approved"
