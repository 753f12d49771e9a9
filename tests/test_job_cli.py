"""The job commands with CliRunner: set-up, depth, record export and audit; and bad input,
which exits 2 with one line naming the file and field and leaves no run folder."""

from __future__ import annotations

import csv
import json
import shutil
from datetime import timedelta
from pathlib import Path

import pytest
from click.testing import CliRunner
from test_job_data import build_job

from boretrace.cli import main
from boretrace.job import process_job, read_records
from boretrace.job.audit import read_audit, sha256_file
from boretrace.tables import format_time, parse_time


def run(args, code=0):
    result = CliRunner().invoke(main, [str(a) for a in args])
    assert result.exit_code == code, result.output + str(result.exception)
    assert "Traceback" not in result.output
    return result


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    return build_job(tmp_path_factory.mktemp("cli"))


@pytest.fixture
def job(case, tmp_path) -> Path:
    target = tmp_path / "job"
    shutil.copytree(case.job_dir, target)
    return target


def no_run_left(job: Path) -> bool:
    runs = job / "runs"
    return not runs.exists() or not any(runs.iterdir())


def test_init_add_depth_records_and_the_audit_log(case, tmp_path):
    job = tmp_path / "new"
    site = ["--latitude", 34, "--longitude", 108.9, "--height", 420]
    run(["job", "init", job, "--cal", case.cal, "--well", "GT-7", *site, "--crs", "EPSG:32649",
         "--tool-serial", 42])  # fmt: skip
    doc = json.loads((job / "job.json").read_text())
    assert doc["format"] == "boretrace-job" and doc["crs"] == "EPSG:32649"
    assert doc["tool_serial"] == 42 and doc["clock_checks"] == [] and doc["wellbore"] == "GT-7"
    assert (job / "cal" / "cal.json").read_bytes() == case.cal.read_bytes()
    again = run(["job", "init", job, "--cal", case.cal, "--well", "X", *site], code=2)
    assert "a job already exists" in again.output

    run(["job", "add-depth", job, case.depth_log])
    refused = run(["job", "add-depth", job, case.depth_log], code=2)
    assert "--replace" in refused.output
    run(["job", "add-depth", job, case.depth_log, "--replace"])

    shutil.copytree(case.job_dir / "raw", job / "raw")
    run(["job", "records", job, "--format", "csv", "-o", tmp_path / "records.csv"])
    run(["job", "records", job, "-o", tmp_path / "records.txt"])
    records = read_records(job / "raw" / "records.bin")
    with open(tmp_path / "records.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert [int(r["seq"]) for r in rows] == [r.seq for r in records]
    for row, rec in zip(rows, records, strict=True):
        assert parse_time(row["time"]).timestamp() == rec.time
        assert row["angles_valid"] == ("1" if rec.has_angles else "0")
        if rec.has_angles:
            assert float(row["inc_deg"]) == rec.inc_deg and float(row["azi_deg"]) == rec.azi_deg
            assert float(row["g1"]) == rec.raw[0]
        else:
            assert row["inc_deg"] == "" and "module timeout" in row["faults"]
    text = (tmp_path / "records.txt").read_text().splitlines()
    table = text[text.index(next(t for t in text if t.startswith("---"))) + 1 :]
    assert len(table) == len(records)
    for line, rec in zip(table, records, strict=True):
        fields = line.split()
        assert int(fields[0]) == rec.seq and fields[1] == format_time(rec.timestamp)
        if rec.has_angles:
            assert float(fields[2]) == pytest.approx(rec.inc_deg, abs=5e-5)
            assert float(fields[6]) == pytest.approx(rec.borehole_temp_c, abs=5e-3)

    audit = read_audit(job)
    assert [e["command"] for e in audit] == ["job init"] + ["job add-depth"] * 2 + [
        "job records"
    ] * 2
    assert audit[1]["inputs"] == {str(case.depth_log.resolve()): sha256_file(case.depth_log)}
    assert audit[-1]["inputs"]["raw/records.bin"] == sha256_file(job / "raw" / "records.bin")
    assert all(e["software"].startswith("boretrace ") for e in audit)


def flip_byte(job: Path, offset: int) -> None:
    path = job / "raw" / "records.bin"
    data = bytearray(path.read_bytes())
    data[offset] ^= 0x40
    path.write_bytes(bytes(data))


def edit_json(path: Path, **changes) -> None:
    doc = json.loads(path.read_text())
    for key, value in changes.items():
        if value is None:
            doc.pop(key)
        else:
            doc[key] = value
    path.write_text(json.dumps(doc))


def shift_depth_log(job: Path) -> None:
    path = job / "depth" / "depth_log.csv"
    lines = path.read_text().splitlines()
    out = [lines[0]]
    for line in lines[1:]:
        stamp, rest = line.split(",", 1)
        out.append(format_time(parse_time(stamp) + timedelta(days=1)) + "," + rest)
    path.write_text("\n".join(out) + "\n")


CORRUPTIONS = {
    "crc": (lambda j: flip_byte(j, 5 * 64 + 17), [], "record 5 (bytes 320-383) fails its CRC-32"),
    "length": (
        lambda j: (j / "raw" / "records.bin").write_bytes(
            (j / "raw" / "records.bin").read_bytes() + b"\x00" * 10
        ),
        [],
        "not a whole number of 64-byte records",
    ),
    "count": (
        lambda j: edit_json(j / "raw" / "download.json", records=99),
        [],
        "download.json: field 'records'",
    ),
    "log crc": (
        lambda j: edit_json(j / "raw" / "download.json", log_crc=12345),
        [],
        "download.json: field 'log_crc'",
    ),
    "serial": (
        lambda j: edit_json(j / "raw" / "download.json", serial=43),
        [],
        "downloaded from tool 43, but the job is for tool 42",
    ),
    "job field": (
        lambda j: edit_json(j / "job.json", latitude_deg=None),
        [],
        "job.json: field 'latitude_deg': missing key",
    ),
    "clock check": (
        lambda j: edit_json(j / "job.json", clock_checks=[{"pc_time": "yesterday"}]),
        [],
        "job.json: field 'clock_checks[0].pc_time'",
    ),
    "depth log": (shift_depth_log, [], "depth_log.csv: field 'time': the depth log covers"),
    "no depth": (
        lambda j: (j / "depth" / "depth_log.csv").unlink(),
        [],
        "the job has no depth",
    ),
    "no manual": (lambda j: None, ["--depth", "manual"], "manual.csv: --depth manual"),
    "model": (lambda j: None, ["--model", "nope"], "--model: no built-in model"),
    "cal": (lambda j: None, ["--cal", "missing.json"], "missing.json: file not found"),
    "crs": (
        lambda j: edit_json(j / "job.json", crs="EPSG:32633"),
        [],
        "job.json: field 'crs': (34, 108.9) is outside the area of use of EPSG:32633",
    ),
}


@pytest.mark.parametrize("name", list(CORRUPTIONS))
def test_bad_input_is_refused_naming_the_file_and_nothing_is_written(job, name):
    corrupt, options, message = CORRUPTIONS[name]
    corrupt(job)
    result = run(["process", job, *options], code=2)
    assert message in result.output
    assert len(result.output.strip().splitlines()) == 1
    assert no_run_left(job)
    assert not any(e["command"] == "process" for e in read_audit(job))


def test_a_failure_while_writing_leaves_no_partial_run(job, monkeypatch):
    import boretrace.job.outputs as outputs

    def broken(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(outputs, "write_report", broken)
    with pytest.raises(OSError, match="disk full"):
        process_job(job)
    assert no_run_left(job)


def test_bad_set_up_and_depth_files_are_refused(case, tmp_path, job):
    site = ["--longitude", 108.9, "--height", 420]
    bad = run(["job", "init", tmp_path / "a", "--cal", case.cal, "--well", "W", "--latitude", 95,
               *site], code=2)  # fmt: skip
    assert "--latitude" in bad.output and not (tmp_path / "a").exists()
    bad = run(["job", "init", tmp_path / "b", "--cal", case.cal, "--well", "W", "--latitude", 34,
               *site, "--crs", "EPSG:32633"], code=2)  # fmt: skip
    assert "--crs" in bad.output and "area of use" in bad.output
    assert not (tmp_path / "b").exists()

    log = tmp_path / "log.csv"
    log.write_text("time,depth_m\n2026-03-01T08:00:00Z,10\n2026-03-01T07:59:59Z,11\n")
    bad = run(["job", "add-depth", job, log, "--replace"], code=2)
    assert f"{log}:3: field 'time': times must increase" in bad.output
    manual = tmp_path / "manual.csv"
    manual.write_text("record,md_m\n1,50\n1.5,60\n")
    bad = run(["job", "add-depth", job, manual, "--manual"], code=2)
    assert f"{manual}:3: field 'record'" in bad.output
    assert not (job / "depth" / "manual.csv").exists()
    assert [e["command"] for e in read_audit(job)].count("job add-depth") == 1


def test_every_job_command_has_help():
    for args in (["job"], ["job", "init"], ["job", "add-depth"], ["job", "records"], ["process"]):
        assert "Usage" in run([*args, "--help"]).output


def test_times_without_a_zone_are_refused_unless_the_zone_is_given(tmp_path, job):
    """A winch log written in local time without an offset is never taken as UTC: it is
    refused naming the line and --timezone; with --timezone the job keeps it in UTC."""
    log = tmp_path / "local.csv"
    log.write_text("time,depth_m\n2026-03-01 08:00:00,10\n2026-03-01 08:00:10,11\n")
    bad = run(["job", "add-depth", job, log, "--replace"], code=2)
    assert f"{log}:2: field 'time': a time without a zone offset" in bad.output
    assert "--timezone" in bad.output
    bad = run(["job", "add-depth", job, log, "--replace", "--timezone", "Mars/Olympus"], code=2)
    assert "--timezone" in bad.output and "not a time zone" in bad.output
    run(["job", "add-depth", job, log, "--replace", "--timezone", "+08:00"])
    kept = (job / "depth" / "depth_log.csv").read_text()
    assert "2026-03-01T00:00:00.000Z" in kept and "2026-03-01T00:00:10.000Z" in kept
    run(["job", "add-depth", job, log, "--replace", "--timezone", "Asia/Shanghai"])
