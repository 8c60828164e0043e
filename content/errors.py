"""Errors a user can cause: the CLI prints these as one clear message, never a traceback."""

from __future__ import annotations

from snhc.content.diagnostics import Diagnostic


class SnhcError(Exception):
    """Base of every error caused by user input (a bad file, a missing camera, ...)."""


class ParseError(SnhcError):
    """A malformed input file, located by file, line and column (1-based): its `diagnostic`
    (code "parse/error" unless the reader says more) is what `str()` prints."""

    def __init__(self, message: str, file: str, line: int, column: int = 0, *,
                 code: str = "parse/error") -> None:
        self.diagnostic = Diagnostic(code, message, str(file), line, column)
        super().__init__(str(self.diagnostic))

    @property
    def message(self) -> str:
        return self.diagnostic.message

    @property
    def file(self) -> str:
        return self.diagnostic.file

    @property
    def line(self) -> int:
        return self.diagnostic.line

    @property
    def column(self) -> int:
        return self.diagnostic.column


class ConfigError(SnhcError, ValueError):
    """An option or setting out of range (a NaN smoothing factor, a size of 0x0, ...); a
    ValueError too, so code that catches ValueError for a bad argument keeps working."""


class SourceError(SnhcError):
    """An input that cannot be read or has gone: a missing or undecodable video, a vanished
    camera, an animation source that cannot open."""


class OutputError(SnhcError):
    """An output that cannot be written (read-only, a folder where a file is meant, full disk)."""


class NoDisplayError(SnhcError):
    """A window was asked for where there is no display (no $DISPLAY, no Wayland)."""


class NoContextError(SnhcError):
    """No OpenGL context could be made (no EGL/OSMesa driver, or too old an OpenGL)."""
