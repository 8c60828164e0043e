"""A tracking run's output files, safe for what was there before.

Every output is checked before anything is written (`check_outputs`: the project's output
checks, `snhc.content.outputs`, and each output's format by its suffix: `--out` a `.bap`,
`--csv` a `.csv`, `--debug-video` a `.mp4`, a `.gif` or a folder), then written under the one
staging scheme (a hidden temporary beside it, flushed as it goes). `TrackOutputs.finish` decides
at the end: a run that ended puts its files in place, except a `.bap` without a single tracked
frame (a run that found no person leaves an existing `--out` as it was and writes none); an
interrupted run (Ctrl-C) or one whose writing failed keeps its files, complete for what was
tracked, as `NAME.partial.EXT` beside each output, never over an existing file.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from snhc.content.errors import OutputError
from snhc.content.outputs import check_distinct, check_file

if TYPE_CHECKING:
    from snhc.content.bap import BapWriter
    from snhc.content.outputs import Staged
    from snhc.tracker.capture import Frame
    from snhc.tracker.debug import DebugVideo
    from snhc.tracker.pipeline import Observation
    from snhc.tracker.table import MeasurementTable


def check_outputs(*, out: Any = None, debug_video: Any = None, csv: Any = None,
                  inputs: list[Path] | tuple = ()) -> None:
    """Refuse (OutputError, one line) any output that cannot or must not be written."""
    from snhc.engine.video import check_output, output_kind

    check_distinct([p for p in (out, debug_video, csv) if p is not None])
    if out is not None:
        check_file(out, inputs=inputs, suffixes=(".bap",), what="a BAP file")
    if csv is not None:
        check_file(csv, inputs=inputs, suffixes=(".csv",), what="the measurement table")
    if debug_video is not None:
        check_output(Path(debug_video), output_kind(debug_video), inputs)


class TrackOutputs:
    """A run's writers, each on its staged temporary: the .bap (`out`), the debug video and the
    measurement table (each optional). If one cannot be opened, none is left behind."""

    def __init__(self, name: str, fps: float, size: tuple[int, int], out: Any = None,
                 debug_video: Any = None, csv: Any = None) -> None:
        self.bap: BapWriter | None = None
        self.debug: DebugVideo | None = None
        self.table: MeasurementTable | None = None
        try:
            self._open(name, fps, size, out, debug_video, csv)
        except BaseException:
            for writer in self.writers:
                writer.abort()
            raise

    def _open(self, name: str, fps: float, size: tuple[int, int], out: Any, debug_video: Any,
              csv: Any) -> None:
        if out:
            from snhc.content.bap import BapWriter
            from snhc.tracker.baps import NBAPS_OUT

            self.bap = BapWriter(out, "snhc_head", fps, NBAPS_OUT,
                                 comments=(f"head BAPs tracked from {name}",))
        if debug_video:
            from snhc.tracker.debug import DebugVideo

            self.debug = DebugVideo(debug_video, fps, size)
        if csv:
            from snhc.tracker.table import MeasurementTable

            self.table = MeasurementTable(csv)

    @property
    def writers(self) -> list[BapWriter | DebugVideo | MeasurementTable]:
        return [w for w in (self.bap, self.debug, self.table) if w is not None]

    def write(self, frame: Frame, obs: Observation | None, phase: str = "") -> None:
        """One analysed frame: its observation (None for a reference frame) into each."""
        if obs is not None and obs.found and self.bap is not None:
            self.bap.write_frame(obs.frame, obs.values, obs.mask)
        if obs is not None and self.table is not None:
            self.table.write(obs)
        if self.debug is not None:
            self.debug.write(frame, obs, phase)

    def close(self) -> str | None:
        """Finish every writer's file; why one failed (a full disk), or None."""
        failure = None
        for writer in self.writers:
            try:
                writer.finish()
            except OSError as exc:  # OutputError included
                failure = str(getattr(exc, "strerror", None) or exc)
        return failure

    def finish(self, keep_partial: bool) -> list[Path]:
        """Put each file in place, or (`keep_partial`: an interrupted or failed run) keep it as
        NAME.partial.EXT; a .bap without frames is dropped either way. Returns the files left."""
        left = []
        for writer in self.writers:
            staged: Staged = writer.staged
            if self.bap is not None and writer is self.bap and self.bap.frames_written == 0:
                staged.discard()  # nothing tracked: an existing --out stays, no empty one
            elif keep_partial:
                left.append(staged.keep())
            else:
                try:
                    left.append(staged.commit())
                except OutputError:  # the rename failed: what was tracked is kept all the same
                    left.append(staged.keep())
        return left
