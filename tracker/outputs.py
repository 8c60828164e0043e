"""A tracking run's output files, safe for what was there before.

Every output is checked before anything is written (`check_outputs`: not a folder, not under a
regular file, in a writable folder, not one of the inputs, not twice the same file), then
written under a temporary name beside it (`STEM.partial.EXT`, flushed as it goes) and renamed
over the final name only when the run ends (`Staged.commit`). So a typo'd or undecodable
video, a refused reference phase or an output that cannot be opened leaves an existing file
untouched, and an interrupted run keeps its partial file under the temporary name.
`TrackOutputs` holds a run's writers on their partial files.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from snhc.content.errors import OutputError

if TYPE_CHECKING:
    from snhc.content.bap import BapWriter
    from snhc.tracker.capture import Frame
    from snhc.tracker.debug import DebugVideo
    from snhc.tracker.pipeline import Observation
    from snhc.tracker.table import MeasurementTable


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


class TrackOutputs:
    """A run's writers, each on its partial file: the .bap (`out`), the debug video and the
    measurement table (each optional). If one cannot be opened, none is left behind."""

    def __init__(self, name: str, fps: float, size: tuple[int, int], out: Any = None,
                 debug_video: Any = None, csv: Any = None) -> None:
        self.staged: list[Staged] = []
        self.bap: BapWriter | None = None
        self.debug: DebugVideo | None = None
        self.table: MeasurementTable | None = None
        try:
            self._open(name, fps, size, out, debug_video, csv)
        except BaseException as exc:
            self.close()
            for s in self.staged:
                s.discard()
            if isinstance(exc, OSError):
                raise OutputError(f"{self.staged[-1].final}: cannot be written "
                                  f"({exc.strerror or exc})") from None
            raise

    def _open(self, name: str, fps: float, size: tuple[int, int], out: Any, debug_video: Any,
              csv: Any) -> None:
        if out:
            from snhc.content.bap import BapWriter
            from snhc.tracker.baps import NBAPS_OUT

            self.bap = BapWriter(self._stage(out), "snhc_head", fps, NBAPS_OUT,
                                 comments=(f"head BAPs tracked from {name}",))
        if debug_video:
            from snhc.tracker.debug import DebugVideo

            self.debug = DebugVideo(self._stage(debug_video), fps, size)
        if csv:
            from snhc.tracker.table import MeasurementTable

            self.table = MeasurementTable(self._stage(csv))

    def _stage(self, path: Any) -> Path:
        self.staged.append(Staged(path))
        return self.staged[-1].tmp

    def write(self, frame: Frame, obs: Observation | None, phase: str = "") -> None:
        """One analysed frame: its observation (None for a reference frame) into each."""
        if obs is not None and obs.found and self.bap is not None:
            self.bap.write_frame(obs.frame, obs.values, obs.mask)
        if obs is not None and self.table is not None:
            self.table.write(obs)
        if self.debug is not None:
            self.debug.write(frame, obs, phase)

    def close(self) -> str | None:
        """Close every writer; why one failed (a full disk), or None."""
        failure = None
        for writer in (self.bap, self.debug, self.table):
            if writer is not None:
                try:
                    writer.close()
                except (OSError, OutputError) as exc:
                    failure = str(getattr(exc, "strerror", None) or exc)
        return failure

    def finish(self, keep_partial: bool) -> list[Path]:
        """Rename each partial file over its final name, or (`keep_partial`: an interrupted
        or failed run) leave them; returns the files left."""
        if keep_partial:
            return [s.tmp for s in self.staged if s.tmp.exists()]
        return [s.commit() for s in self.staged]
