"""A tracking run's output files, safe for what was there before.

Every output is checked before anything is written (`check_outputs`: not a folder, not under a
regular file, in a writable folder, not one of the inputs, not twice the same file), then
written under a temporary name beside it (`STEM.partial.EXT`, flushed as it goes) and renamed
over the final name only when the run ends (`Staged.commit`). So a typo'd or undecodable
video, a refused reference phase or an output that cannot be opened leaves an existing file
untouched, and an interrupted run keeps its partial file under the temporary name.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

from snhc.content.errors import OutputError


def partial_path(path: Path) -> Path:
    """Where `path` is written until the run ends: `head.bap` -> `head.partial.bap`."""
    return path.with_name(f"{path.stem}.partial{path.suffix}")


def check_outputs(outputs: Sequence[Path], inputs: Sequence[Path] = ()) -> None:
    """Refuse (OutputError, one line) any output that cannot or must not be written."""
    seen: dict[Path, Path] = {}
    for out in outputs:
        real = Path(os.path.realpath(out))
        if real in seen:
            raise OutputError(f"{out}: given twice as an output")
        seen[real] = out
        for src in inputs:
            if real == Path(os.path.realpath(src)):
                raise OutputError(f"{out}: is the input; writing it would destroy it")
        _check_writable(out)


def _check_writable(out: Path) -> None:
    if out.is_dir():
        raise OutputError(f"{out}: is a folder; give a file name")
    if out.exists() and not out.is_file():  # /dev/full, a FIFO: never renamed over
        raise OutputError(f"{out}: is not a regular file; give a file name")
    if out.exists() and not os.access(out, os.W_OK):
        raise OutputError(f"{out}: cannot be replaced (no write permission)")
    folder = out.parent
    while not folder.exists():  # the nearest existing ancestor must be a writable folder
        folder = folder.parent
    if not folder.is_dir():
        raise OutputError(f"{out}: {folder} is a file, not a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"{out}: the folder {folder} is not writable")


class Staged:
    """One output: written at `tmp`, moved to `final` by `commit()`."""

    def __init__(self, final: str | Path) -> None:
        self.final = Path(final)
        self.tmp = partial_path(self.final)
        try:
            self.final.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise OutputError(f"{self.final}: cannot make its folder ({exc.strerror})") from None

    def commit(self) -> Path:
        try:
            os.replace(self.tmp, self.final)
        except OSError as exc:
            raise OutputError(f"{self.final}: cannot be written ({exc.strerror}); the run is in "
                              f"{self.tmp}") from None
        return self.final

    def discard(self) -> None:
        self.tmp.unlink(missing_ok=True)
