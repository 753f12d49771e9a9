"""``boretrace ui``: the API's security rules and validation, and the whole workflow in
Debian's chromium (headless, through Playwright) on the demo instrument."""

from __future__ import annotations

import json
import threading
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest

from boretrace.errors import InputError
from boretrace.web.paths import confined
from boretrace.web.server import UiServer, make_server

CHROMIUM = Path("/usr/bin/chromium")
SHOTS = Path(__file__).resolve().parents[1] / "docs" / "screenshots"
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


@pytest.fixture
def server(tmp_path: Path) -> Iterator[UiServer]:
    srv = make_server("127.0.0.1", 0, tmp_path / "ui")
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        yield srv
    finally:
        srv.shutdown()
        srv.server_close()
        srv.session.close()
        thread.join(timeout=5)


def request(
    srv: UiServer, path: str, body: dict | None = None, headers: dict | None = None
) -> tuple[int, dict]:
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(srv.url.rstrip("/") + path, data, headers or {})
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as exc:
        return exc.code, json.loads(exc.read())


def post(srv: UiServer, path: str, body: dict, **headers: str) -> tuple[int, dict]:
    return request(srv, path, body, {"X-CSRF-Token": srv.session.token, **headers})


def test_post_needs_the_csrf_token(server: UiServer) -> None:
    status, data = request(server, "/api/demo", {"on": False})
    assert status == 403 and "CSRF" in data["error"]
    status, _ = request(server, "/api/demo", {"on": False}, {"X-CSRF-Token": "guess"})
    assert status == 403
    status, data = post(server, "/api/demo", {"on": False}, Origin="http://evil.example")
    assert status == 403 and "cross-origin" in data["error"]
    status, data = post(server, "/api/demo", {"on": False})
    assert status == 200 and data["demo"] is False


def test_unknown_host_is_refused(server: UiServer) -> None:
    status, data = request(server, "/api/state", headers={"Host": "attacker.example:80"})
    assert status == 403 and "Host" in data["error"]


def test_paths_stay_in_the_folder(server: UiServer, tmp_path: Path) -> None:
    for path in ("/calibration/../ui.txt", "/calibration/%2e%2e/x", "/calibration//etc/passwd"):
        status, data = request(server, path)
        assert status == 400, path
        assert "job" in data["error"]
    status, data = request(server, "/job/report.html")
    assert status == 400 and "no job is open" in data["error"]
    root = tmp_path / "root"
    root.mkdir()
    (root / "out").symlink_to(tmp_path)
    with pytest.raises(InputError, match="leaves the job folder"):
        confined(root, "out/secret")
    assert confined(root, "a/b.csv") == (root / "a" / "b.csv").resolve()


def test_refused_schedule_gives_the_firmware_reason(server: UiServer) -> None:
    form = {
        "mode": "continuous",
        "latitude": "34",
        "longitude": "108.9",
        "altitude": "450",
        "first_time": "2001-01-01T00:00:00Z",
        "interval_s": "600",
        "count": "5",
        "warmup_s": "60",
        "averaging_s": "60",
        "battery_wh": "40",
    }
    status, data = post(server, "/api/check", form)
    assert status == 200 and not data["ok"]
    assert "not far enough in the future" in data["reason"]
    status, data = post(server, "/api/check", {**form, "count": "many"})
    assert status == 400 and "field 'count'" in data["error"]
    status, data = post(server, "/api/check", {**form, "mode": "timed", "times": ["25:00"]})
    assert status == 400 and "T1" in data["error"]
    status, data = post(server, "/api/save", {**form, "first_time": "2099-01-01T00:00:00Z"})
    assert status == 400 and "not connected" in data["error"]


@pytest.mark.skipif(not CHROMIUM.exists(), reason="Debian's chromium (/usr/bin/chromium) absent")
def test_whole_workflow_in_the_browser(server: UiServer) -> None:
    from playwright.sync_api import expect, sync_playwright

    SHOTS.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.set_default_timeout(60_000)  # a loaded CI machine is slow
            page.goto(server.url)
            page.check("#demo-switch")
            expect(page.locator("#port-list")).to_contain_text("boretrace tool")
            inputs = server.session.workdir / "demo" / "inputs"

            page.click("button[data-page=calibration]")
            page.set_input_files("#six-file", str(inputs / "six_position.csv"))
            page.set_input_files("#rot-file", str(inputs / "rotation.csv"))
            page.click("#calibrate")
            expect(page.locator("#cal-status")).to_have_text("PASS")
            expect(page.locator("#cal-plots img")).to_have_count(2)
            page.screenshot(path=str(SHOTS / "calibration.png"), full_page=True)

            page.click("button[data-page=job]")
            page.fill("#job-name", "demo-job")
            page.click("#create-job")
            expect(page.locator("#job-info")).to_contain_text("job demo-job")

            page.click("button[data-page=device]")
            page.click("#connect")
            expect(page.locator("#info")).to_contain_text("firmware")
            interval = page.locator("input[name=interval_s]")
            good = interval.input_value()
            interval.fill("10")
            expect(page.locator("#verdict")).to_contain_text("interval is shorter")
            interval.fill(good)
            expect(page.locator("#verdict")).to_have_text("the tool would accept this schedule")
            expect(page.locator("#plan")).to_contain_text("measurements")
            page.click("#save")
            expect(page.locator("#message")).to_contain_text("saved")
            page.click("#arm")
            expect(page.locator("#message")).to_contain_text("armed")
            expect(page.locator("#status")).to_contain_text("state done", timeout=90_000)
            page.screenshot(path=str(SHOTS / "device.png"), full_page=True)

            page.click("button[data-page=read]")
            page.click("#download")
            expect(page.locator("#progress-text")).to_contain_text("verified")
            assert page.locator("#records tr").count() > 10
            page.click("#export-txt")
            expect(page.locator("#export-link")).to_contain_text("records.txt")
            page.screenshot(path=str(SHOTS / "read-data.png"), full_page=True)

            page.click("button[data-page=job]")
            page.set_input_files("#depth-file", str(inputs / "depth_log.csv"))
            page.click("#add-depth")
            expect(page.locator("#job-info")).to_contain_text("depth log: yes")
            page.click("#process")
            expect(page.locator("#message")).to_contain_text("processed run", timeout=60_000)
            for fig in ("plan", "section", "temperature", "inout"):
                expect(page.locator(f"#fig-{fig} .main-svg").first).to_be_visible()
            expect(page.locator("#fig-view3d .gl-container").first).to_be_attached()
            flagged = page.locator("#stations td.warn").first
            assert "near_vertical" in (flagged.get_attribute("title") or "")
            page.screenshot(path=str(SHOTS / "job.png"), full_page=True)

            page.click("button[data-page=usage]")
            page.screenshot(path=str(SHOTS / "usage.png"), full_page=True)
        finally:
            browser.close()
    assert list((server.session.job_dir() / "runs").glob("*/report/index.html"))
