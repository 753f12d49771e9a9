"""The one error type for bad user input: it names the file, line and field."""

from __future__ import annotations

from pathlib import Path


class InputError(Exception):
    """Bad input that the user must fix; the CLI prints it and exits with status 2.

    ``source`` is a file path or a command-line option (``--latitude``); ``line``
    is the 1-based physical line in that file, ``field`` the column or key.
    """

    def __init__(
        self,
        message: str,
        source: str | Path | None = None,
        line: int | None = None,
        field: str | None = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.source = None if source is None else str(source)
        self.line = line
        self.field = field

    def __str__(self) -> str:
        where = self.source or ""
        if self.line is not None:
            where += f":{self.line}"
        if self.field is not None:
            where += f": field '{self.field}'"
        return f"{where}: {self.message}" if where else self.message
