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


class ConfigError(SnhcError):
    """An option or setting out of range (a NaN smoothing factor, a size of 0x0, ...)."""


class SourceError(SnhcError):
    """An input that cannot be read or has gone: a missing or undecodable video, a vanished
    camera, an animation source that cannot open."""


class OutputError(SnhcError):
    """An output that cannot be written (read-only, a folder where a file is meant, full disk)."""


class NoDisplayError(SnhcError):
    """A window was asked for where there is no display (no $DISPLAY, no Wayland)."""


class NoContextError(SnhcError):
    """No OpenGL context could be made (no EGL/OSMesa driver, or too old an OpenGL)."""
