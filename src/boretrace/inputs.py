"""Reading what the user gives: numbers, names, text and JSON files, all checked.

One strict reader for each kind of input, shared by every command and table, so that
the same bad input is refused the same way everywhere:

- :func:`parse_number` accepts plain decimal numbers only (``12``, ``-0.5``, ``1e-3``):
  not ``1_000`` (Python's ``float`` reads it as 1000), ``nan``, ``inf``, hexadecimal or
  non-ASCII digits, and nothing whose magnitude overflows to infinity.
- :func:`check_name` refuses control characters (a newline in a well name breaks a LAS
  header) and over-long names.
- :func:`read_bytes` reads only regular files, at most :data:`MAX_INPUT_BYTES` (so
  ``/dev/zero``, a FIFO or a folder is a clear error, not an endless read);
  :func:`read_text` also refuses binary and UTF-16 files with the line at fault;
  :func:`read_json` also refuses ``NaN``/``Infinity`` and numbers that overflow.

Every refusal is an :class:`~boretrace.errors.InputError` naming the file (and line)
or the option.
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
import unicodedata
from pathlib import Path
from typing import Any

from .errors import InputError

MAX_INPUT_BYTES = 256 * 2**20
"""Largest input file read, bytes (256 MiB: a day of a 100 Hz rate log is about 100 MiB)."""

MAX_JSON_BYTES = 64 * 2**20
"""Largest JSON input read, bytes."""

MAX_NAME_LENGTH = 200
"""Longest well, wellbore, tool or calibration name, characters."""

MAX_MD_M = 20_000.0
"""Deepest measured depth accepted anywhere, m (the deepest boreholes are about 12 km)."""

MAX_ROWS = 1_000_000
"""Most rows any command writes to one table (a guard against a typo in a step or count)."""

MAX_MAGNITUDE = 1e12
"""Largest |value| a table cell may have unless its column says otherwise: far beyond any
physical reading here, far below where squares and sums overflow."""

_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)
_INTEGER = re.compile(r"[+-]?[0-9]+", re.ASCII)


def parse_number(text: str) -> float:
    """A finite decimal number from ``text`` (surrounding blanks allowed); ValueError saying
    why not (``1_000``, ``nan``, ``inf``, ``0x10``, ``1e999``, ``١٢`` are all refused)."""
    body = text.strip().replace("\u2212", "-")
    if not _NUMBER.fullmatch(body):
        if "_" in body:
            raise ValueError(f"not a number: {text!r} (write digits without '_')")
        raise ValueError(f"not a number: {text!r}")
    value = float(body)
    if not math.isfinite(value):
        raise ValueError(f"not a finite number: {text!r}")
    return value


def parse_integer(text: str) -> int:
    """A whole number from ``text`` (decimal digits only); ValueError saying why not."""
    body = text.strip().replace("\u2212", "-")
    if not _INTEGER.fullmatch(body):
        raise ValueError(f"not a whole number: {text!r}")
    return int(body)


def parse_numbers(text: str) -> list[float]:
    """Comma-separated finite numbers; ValueError naming the first bad item."""
    return [parse_number(item) for item in text.split(",")]


def is_control(ch: str) -> bool:
    """Whether ``ch`` is a control, format (bidirectional overrides, zero-width) or line
    or paragraph separator character: never in a name, never sent raw to a terminal."""
    return unicodedata.category(ch) in ("Cc", "Cf", "Zl", "Zp")


def printable(text: object) -> str:
    """``text`` with control characters (but newlines) shown as escapes, never sent raw to
    a terminal (names written before they were refused, messages quoting bad input)."""
    return "".join(_escaped(c) if is_control(c) and c != "\n" else c for c in str(text))


def _escaped(c: str) -> str:
    return f"\\x{ord(c):02x}" if ord(c) < 0x100 else f"\\u{ord(c):04x}"


def name_problem(text: str) -> str | None:
    """Why ``text`` cannot be a name (well, wellbore, tool, calibration), or None."""
    if not text.strip():
        return "must not be empty"
    if len(text) > MAX_NAME_LENGTH:
        return f"is {len(text)} characters long; at most {MAX_NAME_LENGTH}"
    for ch in text:
        if is_control(ch):
            return f"contains the control character {ch!r}"
    return None


def check_name(text: str | None, source: str | Path, field: str | None = None) -> str | None:
    """``text`` unchanged if it can be a name (None passes); else InputError."""
    if text is None:
        return None
    problem = name_problem(text)
    if problem:
        raise InputError(f"the name {problem}", source, field=field)
    return text


def read_bytes(path: str | Path, limit: int | None = None) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes (default
    :data:`MAX_INPUT_BYTES`); InputError otherwise.

    The file is opened without blocking (a FIFO does not hang) and checked on the open
    descriptor, so what is checked is what is read."""
    source = str(path)
    limit = MAX_INPUT_BYTES if limit is None else limit
    if source == "":
        raise InputError("an empty file name", "''")
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise InputError("file not found", source) from None
    except IsADirectoryError:
        raise InputError("is a folder, not a file", source) from None
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror}", source) from None
    try:
        info = os.fstat(fd)
        if stat.S_ISDIR(info.st_mode):
            raise InputError("is a folder, not a file", source)
        if not stat.S_ISREG(info.st_mode):
            raise InputError("is a device or special file, not a regular file", source)
        if info.st_size > limit:
            raise InputError(
                f"is {info.st_size / 2**20:.0f} MiB; inputs are read up to {limit / 2**20:.0f} MiB",
                source,
            )
        chunks = []
        size = 0
        while True:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            size += len(chunk)
            if size > limit:
                raise InputError(f"grew past {limit / 2**20:.0f} MiB while being read", source)
            chunks.append(chunk)
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror}", source) from None
    finally:
        os.close(fd)
    return b"".join(chunks)


def _line_of(data: bytes | str, offset: int) -> int:
    newline = b"\n" if isinstance(data, bytes) else "\n"
    return data.count(newline, 0, offset) + 1


def decode_text(data: bytes, source: str) -> str:
    """UTF-8 text (a leading BOM dropped); InputError for UTF-16/32 or binary data."""
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise InputError("is UTF-16 text: save it as UTF-8", source, 1)
    nul = data.find(b"\0")
    if nul >= 0:
        raise InputError("is not a text file (a NUL byte)", source, _line_of(data, nul))
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(
            f"is not UTF-8 text (byte 0x{data[exc.start]:02x})", source, _line_of(data, exc.start)
        ) from None
    return text


def read_text(path: str | Path, limit: int | None = None) -> str:
    """A UTF-8 text file, bounded and checked (see :func:`read_bytes`, :func:`decode_text`)."""
    return decode_text(read_bytes(path, limit), str(path))


def _first_token(text: str, token: str) -> int:
    """Offset of the first ``token`` outside a JSON string (for the line of an error)."""
    for match in re.finditer(r'"(?:[^"\\]|\\.)*"|' + re.escape(token), text):
        if not match.group(0).startswith('"'):
            return match.start()
    return 0


def parse_json(text: str, source: str) -> Any:
    """JSON text → Python; InputError naming the line of a syntax error, a ``NaN`` or
    ``Infinity``, or a number that overflows (``1e999``)."""

    def constant(token: str) -> Any:
        raise _BadNumber(token, f"{token} is not a number JSON allows")

    def number(token: str) -> float:
        value = float(token)
        if not math.isfinite(value):
            raise _BadNumber(token, f"the number {token} is too large")
        return value

    def integer(token: str) -> int:
        if len(token) > 300:
            raise _BadNumber(token, f"the number {token[:20]}… is too large")
        return int(token)

    try:
        return json.loads(text, parse_constant=constant, parse_float=number, parse_int=integer)
    except _BadNumber as exc:
        raise InputError(
            exc.message, source, _line_of(text, _first_token(text, exc.token))
        ) from None
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON: {exc.msg}", source, exc.lineno) from None
    except RecursionError:
        raise InputError("not valid JSON: nested too deeply", source) from None


class _BadNumber(ValueError):
    def __init__(self, token: str, message: str) -> None:
        super().__init__(message)
        self.token, self.message = token, message


def read_json(path: str | Path, limit: int | None = None) -> Any:
    """A JSON file, bounded (default :data:`MAX_JSON_BYTES`) and checked (any top-level
    value)."""
    return parse_json(read_text(path, MAX_JSON_BYTES if limit is None else limit), str(path))


def json_number(
    doc: Any,
    key: str,
    source: str | Path,
    where: str | None = None,
    lo: float | None = None,
    hi: float | None = None,
) -> float:
    """``doc[key]`` as a finite number within [``lo``, ``hi``]; InputError naming the key
    (``where``, default ``key``). A JSON number, or a text holding one (strictly read)."""
    field = where or key
    try:
        value = doc[key]
    except KeyError:
        raise InputError("missing key", source, field=field) from None
    except (TypeError, IndexError):
        raise InputError("expected an object", source, field=field) from None
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise InputError(f"not a number: {value!r}", source, field=field)
    if isinstance(value, str):
        try:
            value = parse_number(value)
        except ValueError as exc:
            raise InputError(str(exc), source, field=field) from None
    number = float(value)
    if not math.isfinite(number):
        raise InputError("not a finite number", source, field=field)
    if lo is not None and number < lo:
        bound = f"{lo:g} to {hi:g}" if hi is not None else f"at least {lo:g}"
        raise InputError(f"{number:g} is outside {bound}", source, field=field)
    if hi is not None and number > hi:
        bound = f"{lo:g} to {hi:g}" if lo is not None else f"at most {hi:g}"
        raise InputError(f"{number:g} is outside {bound}", source, field=field)
    return number


def json_array(raw: Any, source: str | Path, field: str) -> Any:
    """A JSON number or nested list of numbers as a float array; InputError for a text,
    a true/false, a null, a ragged list or a non-finite number."""
    import numpy as np

    def numbers_only(value: Any) -> bool:
        if isinstance(value, list):
            return all(numbers_only(v) for v in value)
        return isinstance(value, int | float) and not isinstance(value, bool)

    if not numbers_only(raw):
        raise InputError("not numeric (numbers or lists of numbers only)", source, field=field)
    try:
        array = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise InputError("not numeric: a ragged list", source, field=field) from None
    if not np.all(np.isfinite(array)):
        raise InputError("contains a non-finite number", source, field=field)
    return array
