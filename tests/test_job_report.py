"""The survey report as a client's QA reads it (issue 22): every item on its own page,
printable to A4 (chromium's print to PDF through Playwright), the same rows in the TXT
export's header and the CSV export's meta file."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from test_job_data import build_job

from boretrace.job import process_job, update_job

CHROMIUM = Path("/usr/bin/chromium")
ARGS = ["--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking"]
A4_PT = (595.92, 842.88)  # 210 x 297 mm
CONTENT_PX = round((210 - 2 * 12) / 25.4 * 96)  # A4 less the 12 mm margins, CSS px
ITEMS = (
    "Tie-on row", "Depth reference", "Depth reference elevation", "Tool", "MD range",
    "Error model", "Operating mode", "Wireline", "In/out comparison", "Pairs",
    "Statistical test", "Pre-job check", "Post-job check", "Calibration date", "Expires",
)  # fmt: skip
SECTIONS = ("SURVEY AND TIE-ON", "SURVEY PROGRAM", "DEPTH", "CALIBRATION AND PRE-/POST-JOB "
            "CHECKS", "QC SUMMARY")  # fmt: skip


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    case = build_job(tmp_path_factory.mktemp("report"), check_attitude=(30.0, 120.0),
                     post_check=True)  # fmt: skip
    update_job(
        case.job_dir,
        survey={"depth_reference": "RKB", "depth_reference_elevation_m": 1255.4,
                "ground_elevation_m": 1248.0, "client": "Field QA Ltd"},
        checks={"stand": {"inc_deg": 30.0, "azi_deg": 120.0}},
        settings={"mode": "continuous", "interval_s": 180, "warmup_s": 60, "averaging_s": 60},
    )  # fmt: skip
    return process_job(case.job_dir)


def test_every_qa_item_is_in_the_report_txt_and_csv_meta(run):
    text = (run.run_dir / "report" / "report.txt").read_text()
    for title in SECTIONS:
        assert f"\n{title}\n" in f"\n{text}"
    rows = dict(
        (item.strip(), value.strip())
        for line in text.splitlines()
        if " : " in line
        for item, value in [line.split(" : ", 1)]
    )
    for item in ITEMS:
        assert item in rows, item
    assert rows["Depth reference"] == "RKB (rotary kelly bushing)"
    assert rows["Depth reference elevation"] == "1255.40 m above MSL"
    assert rows["Pre-job check"] == "pass" and rows["Post-job check"] == "pass"
    mode = "continuous schedule, every 180 s, warm-up 60 s, averaging 60 s"
    assert rows["Operating mode"] == mode
    assert rows["Tie-on row"].startswith("MD 0.00 m, inc 0.000 deg")
    export = (run.run_dir / "exports" / "GT-7.txt").read_text()
    assert text in export  # the same block in the TXT export's header
    meta = json.loads((run.run_dir / "exports" / "GT-7.csv.meta.json").read_text())
    as_rows = {r[0]: r[1] for s in meta["survey_report"] for r in s["rows"]}
    assert all(as_rows[i] == rows[i] for i in ITEMS)
    page = (run.run_dir / "report" / "index.html").read_text()
    assert page.count('<section class="page"') >= len(SECTIONS) + 8
    assert "Field QA Ltd" in page and "rotary kelly bushing" in page


@pytest.mark.skipif(not CHROMIUM.exists(), reason="Debian's chromium (/usr/bin/chromium) absent")
def test_the_report_prints_on_a4_one_section_per_page(run, tmp_path):
    from playwright.sync_api import sync_playwright

    page_file = run.run_dir / "report" / "index.html"
    pdf = tmp_path / "report.pdf"
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        page = browser.new_page(viewport={"width": CONTENT_PX, "height": 1000})
        page.goto(page_file.as_uri())
        page.emulate_media(media="print")
        layout = page.evaluate(
            """() => ({
                width: document.documentElement.scrollWidth,
                tables: [...document.querySelectorAll('table')].map(
                    t => t.getBoundingClientRect().right),
                breaks: [...document.querySelectorAll('section.page')].map(
                    s => getComputedStyle(s).breakBefore),
                images: [...document.images].every(i => i.complete && i.naturalWidth > 0),
            })"""
        )
        page.pdf(path=str(pdf), prefer_css_page_size=True, print_background=True)
        browser.close()
    assert layout["width"] <= CONTENT_PX + 1  # nothing wider than the printed page
    assert max(layout["tables"]) <= CONTENT_PX + 1
    assert layout["breaks"][0] in ("auto", "") and set(layout["breaks"][1:]) == {"page"}
    assert layout["images"]
    data = pdf.read_bytes()
    boxes = re.findall(rb"/MediaBox\s*\[\s*0 0 ([\d.]+) ([\d.]+)\s*\]", data)
    assert boxes and all(
        (abs(float(w) - A4_PT[0]) < 1 and abs(float(h) - A4_PT[1]) < 1) for w, h in boxes
    )
    pages = len(re.findall(rb"/Type\s*/Page[^s]", data))
    assert pages >= len(layout["breaks"])  # every section on a page of its own
