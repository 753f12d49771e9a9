"""The HTTP server: static files, the job's files and the JSON API, with the security
rules of docs/ui.md (local by default, Host and Origin checked, a CSRF token on every
POST, files confined to the job folder)."""

from __future__ import annotations

import hmac
import json
import mimetypes
import threading
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, unquote, urlsplit

import plotly

from ..errors import InputError
from . import api
from .paths import confined
from .session import Session

STATIC = resources.files(__package__) / "static"
PLOTLY_JS = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
MAX_BODY = 50_000_000
TOKEN_HEADER = "X-CSRF-Token"


class UiServer(ThreadingHTTPServer):
    """A threading HTTP server that carries the page's session."""

    daemon_threads = True

    def __init__(self, address: tuple[str, int], session: Session) -> None:
        super().__init__(address, Handler)
        self.session = session
        self.session_lock = threading.Lock()  # one state-changing request at a time

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        return f"http://{host}:{port}/"

    def allowed_hosts(self) -> set[str]:
        """Host header values this server answers (guards against DNS rebinding)."""
        host, port = self.server_address[:2]
        return {f"{h}:{port}" for h in (host, "127.0.0.1", "localhost", "[::1]")}


class Handler(BaseHTTPRequestHandler):
    """One request: route it, answer JSON errors for bad input."""

    server: UiServer
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:
        """Quiet: the page shows what matters."""

    # ---- answers ----

    def _send(self, status: int, body: bytes, ctype: str) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.send_header("X-Frame-Options", "DENY")
        self.send_header(
            "Content-Security-Policy",
            "default-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'; "
            "script-src 'self' 'unsafe-eval'; frame-ancestors 'none'",
        )
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status: int, data: Any) -> None:
        self._send(status, json.dumps(data, default=str).encode(), "application/json")

    def _error(self, status: int, message: str) -> None:
        self._json(status, {"error": message})

    def _file(self, path: Path) -> None:
        if not path.is_file():
            self._error(HTTPStatus.NOT_FOUND, "no such file")
            return
        ctype = mimetypes.guess_type(path.name)[0] or "application/octet-stream"
        self._send(HTTPStatus.OK, path.read_bytes(), ctype)

    # ---- checks ----

    def _host_ok(self) -> bool:
        return self.headers.get("Host", "") in self.server.allowed_hosts()

    def _post_ok(self) -> str | None:
        """Why a POST is refused (None: accepted)."""
        origin = self.headers.get("Origin")
        if origin is not None and origin != f"http://{self.headers.get('Host')}":
            return "cross-origin request refused"
        token = self.headers.get(TOKEN_HEADER, "")
        if not hmac.compare_digest(token.encode(), self.server.session.token.encode()):
            return "missing or wrong CSRF token: reload the page"
        return None

    # ---- methods ----

    def do_GET(self) -> None:
        if not self._host_ok():
            self._error(HTTPStatus.FORBIDDEN, "unknown Host header")
            return
        url = urlsplit(self.path)
        path = unquote(url.path)
        session = self.server.session
        try:
            if path in ("/", "/index.html"):
                page = (STATIC / "index.html").read_text().replace("{{token}}", session.token)
                self._send(HTTPStatus.OK, page.encode(), "text/html; charset=utf-8")
            elif path == "/static/plotly.min.js":
                self._file(PLOTLY_JS)
            elif path.startswith("/static/"):
                self._file(confined(Path(str(STATIC)), path.removeprefix("/static/")))
            elif path.startswith("/job/"):
                self._file(confined(session.job_dir(), path.removeprefix("/job/")))
            elif path.startswith("/calibration/"):
                base = session.calibration_dir
                self._file(confined(base, path.removeprefix("/calibration/")))
            elif path.startswith("/demo/"):
                if session.demo is None:
                    raise InputError("the demo is off")
                self._file(session.demo.file(path.removeprefix("/demo/")))
            elif path in api.GET:
                query = {k: v[-1] for k, v in parse_qs(url.query).items()}
                self._json(HTTPStatus.OK, api.GET[path](session, query))
            else:
                self._error(HTTPStatus.NOT_FOUND, f"no such page: {path}")
        except InputError as exc:
            self._error(HTTPStatus.BAD_REQUEST, str(exc))
        except Exception as exc:  # the page must hear of it; the server keeps running
            self._error(HTTPStatus.INTERNAL_SERVER_ERROR, f"internal error: {exc}")

    def do_POST(self) -> None:
        if not self._host_ok():
            self._error(HTTPStatus.FORBIDDEN, "unknown Host header")
            return
        refused = self._post_ok()
        if refused:
            self._error(HTTPStatus.FORBIDDEN, refused)
            return
        handler = api.POST.get(urlsplit(self.path).path)
        try:
            length = int(self.headers.get("Content-Length") or 0)
            if not 0 <= length <= MAX_BODY:
                raise InputError("request body too large")
            raw = self.rfile.read(length) if length else b"{}"
            if handler is None:
                self._error(HTTPStatus.NOT_FOUND, "no such action")
                return
            try:
                body = json.loads(raw)
            except (ValueError, UnicodeDecodeError):
                raise InputError("the request body is not JSON") from None
            if not isinstance(body, dict):
                raise InputError("the request body must be a JSON object")
            with self.server.session_lock:
                self._json(HTTPStatus.OK, handler(self.server.session, body))
        except InputError as exc:
            self._error(HTTPStatus.BAD_REQUEST, str(exc))
        except Exception as exc:  # the page must hear of it; the server keeps running
            self._error(HTTPStatus.INTERNAL_SERVER_ERROR, f"internal error: {exc}")


def make_server(host: str, port: int, workdir: Path) -> UiServer:
    """A server bound to ``host:port`` (0: a free port) over a session in ``workdir``."""
    workdir.mkdir(parents=True, exist_ok=True)
    return UiServer((host, port), Session(workdir))
