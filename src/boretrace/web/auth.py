"""Who uses the page (docs/ui.md, "Sign-in and roles").

- **Local** (the server bound to 127.0.0.1, localhost or ::1): one user, the person at the
  computer: their login name ($BORETRACE_USER, else the OS login, as the command line's
  ``--user`` defaults), role admin, no sign-in. The CSRF token is the server's (new each
  time it starts).
- **Team** (``boretrace ui --host ADDRESS``): every request but the page itself, its
  static assets and the sign-in needs a session cookie. Sign-in checks the user's argon2
  hash in the database (``boretrace db user add``); an unknown user and a wrong password
  get the same answer after the same work, and failures are rate-limited per (user name,
  client address): a stranger cannot lock a user out from elsewhere, nor a whole team
  behind one proxy. The client address is the connection's, or, from a configured
  trusted proxy (``--trusted-proxy``), the last address its ``X-Forwarded-For`` names
  that is not itself a trusted proxy. The counter is taken before the password is
  checked, so concurrent tries cannot all pass a nearly full window. A session is a
  random id (the cookie: HttpOnly, SameSite=Strict, Path=/) kept in memory here with its
  own CSRF token; it ends after 30 minutes idle, 12 hours after sign-in, at sign-out,
  when the server stops, or as soon as the user's password or role changes or the user
  is disabled (each request compares the user's credential stamp in the database with
  the one at sign-in).

Roles are checked by the server for every action: a surveyor runs the tool, processes
and submits runs and adds them to the database; a reviewer approves and rejects; an
admin does everything. Reading, the live schedule check and the clearance are open to
every signed-in user.
"""

from __future__ import annotations

import secrets
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from .said import PageError, said

COOKIE = "boretrace_session"
IDLE_S = 30 * 60.0
ABSOLUTE_S = 12 * 3600.0
MAX_FAILURES = 5
"""Failed sign-ins of one user name from one client address within FAILURE_WINDOW_S
before sign-in is refused for that pair until the window has passed."""
FAILURE_WINDOW_S = 300.0
MAX_TRACKED = 10_000
"""Failure records kept before the expired ones are dropped (memory stays bounded)."""
BAD_SIGN_IN = "sign-in failed: unknown user or wrong password"
LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")

PERMISSIONS: dict[str, frozenset[str]] = {
    "surveyor": frozenset({"survey"}),
    "reviewer": frozenset({"review"}),
    "admin": frozenset({"survey", "review", "admin"}),
}


class SignInRefused(PageError):
    """Too many failed sign-ins: HTTP 429."""


class RoleRefused(PageError):
    """The signed-in user's role does not allow the action: HTTP 403."""


@dataclass
class Who:
    """A signed-in user (or the local one) and the session's CSRF token."""

    user: str
    role: str
    token: str = field(default_factory=lambda: secrets.token_urlsafe(32))
    sid: str = field(default_factory=lambda: secrets.token_urlsafe(32))
    created: float = 0.0
    last: float = 0.0
    stamp: str | None = None

    def may(self, permission: str | None) -> bool:
        return permission is None or permission in PERMISSIONS.get(self.role, frozenset())

    def require(self, permission: str | None) -> None:
        if not self.may(permission):
            raise RoleRefused("role.refused", user=self.user, role=said(f"rolename.{self.role}"),
                              needs=said(f"needs.{permission}"))  # fmt: skip

    def view(self) -> dict[str, object]:
        return {"user": self.user, "role": self.role}


Clock = Callable[[], float]


class Auth:
    """The sessions of one server (team mode) or its one local user."""

    def __init__(
        self,
        team: bool,
        local: Who | None = None,
        clock: Clock = time.monotonic,
        trusted_proxies: frozenset[str] = frozenset(),
        stamp: Callable[[str], str | None] | None = None,
        revoked: Callable[[str], None] | None = None,
    ) -> None:
        self.team = team
        self.local = local
        self.clock = clock
        self.trusted_proxies = trusted_proxies
        self.stamp = stamp
        self.revoked = revoked
        """Told the user whose session ended on a credential change (their tool is freed)."""
        self._lock = threading.Lock()
        self._sessions: dict[str, Who] = {}
        self._failures: dict[tuple[str, str], list[float]] = {}

    def client_address(self, remote: str, forwarded_for: str | None) -> str:
        """The sign-in's client: the connection's address, or behind a trusted proxy the
        last ``X-Forwarded-For`` entry that is not a trusted proxy (entries further left
        are the client's own claims, never trusted)."""
        if remote not in self.trusted_proxies or not forwarded_for:
            return remote
        for hop in reversed([h.strip() for h in forwarded_for.split(",")]):
            if hop and hop not in self.trusted_proxies:
                return hop
        return remote

    # ---- sessions ----

    def lookup(self, sid: str | None) -> Who | None:
        """The session of cookie ``sid`` (its idle time restarts), or None: unknown,
        expired (and then forgotten)."""
        if not self.team:
            return self.local
        if not sid:
            return None
        now = self.clock()
        with self._lock:
            who = self._sessions.get(sid)
            if who is None:
                return None
            if now - who.last > IDLE_S or now - who.created > ABSOLUTE_S:
                del self._sessions[sid]
                return None
        if self.stamp is not None and self.stamp(who.user) != who.stamp:
            self.sign_out(sid)  # the password or role changed, or the user was disabled
            if self.revoked is not None:
                self.revoked(who.user)
            return None
        with self._lock:
            who.last = now
            return who

    def sign_in(self, check: Callable[[str, str], str | None], user: str, password: str,
                client: str) -> Who:  # fmt: skip
        """A new session if ``check(user, password)`` gives the user's role; the same
        refusal for an unknown user and a wrong password; refused while this user name
        from this client has had too many failures. The try counts as a failure before
        the check runs (and is forgiven on success): the count and the decision are one
        step under the lock, so concurrent tries cannot exceed the limit."""
        key = (user.strip().lower(), client)
        now = self.clock()
        with self._lock:
            if len(self._failures) > MAX_TRACKED:
                self._forget_expired(now)
            recent = [t for t in self._failures.get(key, []) if now - t < FAILURE_WINDOW_S]
            if len(recent) >= MAX_FAILURES:
                self._failures[key] = recent
                wait = int(FAILURE_WINDOW_S - (now - recent[0])) + 1
                raise SignInRefused("signin.throttled", s=wait)
            self._failures[key] = [*recent, now]
        role = check(user, password)
        stamp = self.stamp(user.strip()) if self.stamp is not None and role is not None else None
        with self._lock:
            if role is None:
                raise PageError("signin.failed")
            self._failures.pop(key, None)
            who = Who(user.strip(), role, created=now, last=now, stamp=stamp)
            self._sessions[who.sid] = who
            return who

    def _forget_expired(self, now: float) -> None:
        for key in [k for k, ts in self._failures.items() if now - ts[-1] >= FAILURE_WINDOW_S]:
            del self._failures[key]

    def sign_out(self, sid: str | None) -> None:
        with self._lock:
            self._sessions.pop(sid or "", None)

    def count(self) -> int:
        return len(self._sessions)


def cookie_header(who: Who | None) -> tuple[str, str]:
    """The Set-Cookie header of a new session, or the one that ends it."""
    if who is None:
        return ("Set-Cookie", f"{COOKIE}=; HttpOnly; SameSite=Strict; Path=/; Max-Age=0")
    return ("Set-Cookie", f"{COOKIE}={who.sid}; HttpOnly; SameSite=Strict; Path=/")


def cookie_of(header: str, cookie: str = COOKIE) -> str | None:
    """The value of cookie ``cookie`` (the session id) in a Cookie header."""
    for part in header.split(";"):
        name, _, value = part.strip().partition("=")
        if name == cookie:
            return value
    return None
