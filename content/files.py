"""Reading a user's input file whole: a regular file only, and a bounded number of bytes.

A FIFO, a terminal or `/dev/zero` given as an input would block a reader forever or grow its
memory without end; they are refused in one line before a byte is read. The file is opened
without blocking (a FIFO's open would wait for a writer) and checked on the open descriptor, so
what is checked is what is read.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from snhc.content.errors import SourceError


def read_input(path: str | Path, max_bytes: int | None = None, what: str = "file") -> bytes:
    """The bytes of a regular file; SourceError (one line) for anything else, for a file that
    cannot be read, or for one over `max_bytes`."""
    name = str(path)
    try:
        fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise SourceError(f"{name}: cannot read the file: {exc.strerror or exc}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = "a folder, not a regular file" if stat.S_ISDIR(info.st_mode) else (
                "not a regular file")
            raise SourceError(f"{name}: {kind}; give a {what}")
        if max_bytes is not None and info.st_size > max_bytes:
            raise SourceError(f"{name}: {info.st_size:,} bytes, over the {max_bytes:,} a "
                              f"{what} may have")
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb", closefd=False) as fh:
            data = fh.read() if max_bytes is None else fh.read(max_bytes + 1)
    except OSError as exc:
        raise SourceError(f"{name}: cannot read the file: {exc.strerror or exc}") from None
    finally:
        os.close(fd)
    if max_bytes is not None and len(data) > max_bytes:  # it grew while it was read
        raise SourceError(f"{name}: more than the {max_bytes:,} bytes a {what} may have")
    return data
