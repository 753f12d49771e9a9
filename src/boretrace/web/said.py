"""Messages as codes with values (docs/ui.md, "Languages"): the server says
``{"code": …, "values": {…}}`` and the page writes it in its language from
``static/codes.json`` (English and 简体中文, every code in both). A value may itself be
a message (a status word, a field's label) or a list of them, written the same way.

What the page's own code says is made here with :func:`said` and :class:`PageError`. Texts
that come from the processing library (a plan's lines, a heat plan's warnings, a task's
steps, a calibration check's meaning) are English there; :func:`coded` recognises the
known ones by their patterns in the catalogue (``"patterns"``) and gives their codes, and
leaves any other text as it is (it is then shown in English)."""

from __future__ import annotations

import json
import re
from functools import cache
from importlib import resources
from typing import Any

from ..errors import InputError

Said = dict[str, Any]
"""``{"code": str, "values": {name: value}}``; ``"text"``: the English where the code is
not in the catalogue (the firmware's refusal reasons, kept by the device module)."""


@cache
def catalogue() -> dict[str, Any]:
    """``static/codes.json``: ``{"en": {code: text}, "zh": {…}, "patterns": {code: regex}}``."""
    source = resources.files(__package__) / "static" / "codes.json"
    return json.loads(source.read_text(encoding="utf-8"))


@cache
def _patterns() -> list[tuple[re.Pattern[str], str]]:
    return [(re.compile(rx), code) for code, rx in catalogue()["patterns"].items()]


def said(code: str, /, **values: Any) -> Said:
    """A message of the catalogue with its values (KeyError for an unknown code: a typo
    fails at once, in the tests)."""
    if code not in catalogue()["en"]:
        raise KeyError(f"no message {code!r} in static/codes.json")
    return {"code": code, "values": values}


def external(code: str, english_text: str) -> Said:
    """A message whose English is kept elsewhere (the page translates ``code``)."""
    return {"code": code, "values": {}, "text": english_text}


def coded(text: str) -> Said | str:
    """A library text as its message, where a pattern of the catalogue matches all of it
    (its named groups are the values; a group named ``…_text`` that is itself a known
    text is coded too, one named ``…_flags`` is a count of station flags); otherwise the
    text as it is."""
    for pattern, code in _patterns():
        found = pattern.fullmatch(text)
        if found:
            values = {k: _value(k, v) for k, v in found.groupdict().items() if v is not None}
            return {"code": code, "values": values}
    return text


_FLAG_COUNT = re.compile(r"'(\w+)': (\d+)")


def _value(name: str, text: str) -> Any:
    """A pattern's group as its value: coded (``…_text``), a list of flag counts
    (``…_flags``: the library's ``{'moving': 1, …}`` or ``none``), or the text."""
    if name.endswith("_text"):
        return coded(text)
    if name.endswith("_flags"):
        counts = _FLAG_COUNT.findall(text)
        known = [f for f, _ in counts if f"flag.{f}" in catalogue()["en"]]
        if len(known) != len(counts) or (not counts and text != "none"):
            return text
        return [said("flag.count", flag=said(f"flag.{f}"), n=int(n)) for f, n in counts] or (
            said("flag.none")
        )
    return text


def english(message: Said | str | list | Any) -> str:
    """A message in English (the ``message`` and ``error`` fields of the answers, for the
    command line's users and the tests)."""
    if isinstance(message, list):
        return ", ".join(english(m) for m in message)
    if not isinstance(message, dict):
        return str(message)
    template = catalogue()["en"].get(message["code"], message.get("text", message["code"]))
    values = {k: english(v) for k, v in message.get("values", {}).items()}
    return re.sub(r"\{(\w+)\}", lambda m: values.get(m.group(1), m.group(0)), template)


def told(code: str, /, **values: Any) -> dict[str, Any]:
    """An answer's message: in English (``message``) and as its code (``said``)."""
    message = said(code, **values)
    return {"message": english(message), "said": message}


class PageError(InputError):
    """Bad input found by the page's own code, with its message as a code."""

    def __init__(self, code: str, /, field: str | None = None, **values: Any) -> None:
        self.said = said(code, **values)
        super().__init__(english(self.said), field=field)


class Refusal(PageError):
    """A request refused for the state it meets, not for its input: HTTP 409 (another
    tab's job, another user's tool, a task of another job)."""
