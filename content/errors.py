"""Errors a user can cause: the CLI prints these as one clear message, never a traceback."""

from __future__ import annotations


class SnhcError(Exception):
    """Base of every error caused by user input (a bad file, a missing camera, ...)."""


class ParseError(SnhcError):
    """A malformed input file, located by file, line and column (1-based)."""

    def __init__(self, message: str, file: str, line: int, column: int = 0) -> None:
        self.message = message
        self.file = str(file)
        self.line = line
        self.column = column
        where = f"{self.file}:{line}" + (f":{column}" if column else "")
        super().__init__(f"{where}: {message}")
