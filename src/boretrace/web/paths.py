"""File access confined to one folder: no absolute paths, no ``..``, no symlinks out."""

from __future__ import annotations

import re
from pathlib import Path, PurePosixPath

from ..errors import InputError

NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]{0,63}")


def safe_name(name: str, what: str) -> str:
    """A plain file or folder name (letters, digits, ``_ . -``), or an InputError."""
    if not isinstance(name, str) or not NAME.fullmatch(name) or ".." in name:
        raise InputError(
            f"{what} must be 1-64 letters, digits, '_', '.' or '-', starting with a letter "
            f"or digit; got {name!r}",
            field=what,
        )
    return name


def confined(root: Path, relative: str) -> Path:
    """``root / relative`` after checking that it stays inside ``root`` (resolved, so a
    symlink pointing out is refused too)."""
    rel = PurePosixPath(relative.replace("\\", "/"))
    if not relative or rel.is_absolute() or ".." in rel.parts or relative.startswith("~"):
        raise InputError(f"not a path inside the job: {relative!r}", field="path")
    base = root.resolve()
    target = (base / rel).resolve()
    if not target.is_relative_to(base):
        raise InputError(f"leaves the job folder: {relative!r}", field="path")
    return target
