"""One tracking run: a source through a `Tracker` into a .bap file, a debug video and/or a
callback (the live source), ending cleanly however the input ends.

The .bap file is opened before the first frame is read and every frame is flushed as it is
written, so an interrupted run (Ctrl-C, a killed process, a truncated video, a camera that
disappears) leaves a readable file holding every frame tracked so far. Only frames in which
the person was found are written, each numbered by the index of the video frame it came from;
masked-out frames are simply absent (players hold the last pose).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from snhc.tracker.capture import VideoSource
from snhc.tracker.pipeline import Observation, Tracker


@dataclass
class TrackReport:
    source: str
    fps: float
    frames_read: int = 0
    reference_frames: int = 0
    tracked: int = 0  # frames with a person (each one written)
    missing: int = 0  # frames after the reference phase without a person
    first_found: int | None = None  # index of the first frame with a person
    ended: str = ""
    broken: bool = False  # the source failed (truncated file, lost camera)
    stopped: bool = False  # stopped from outside (Ctrl-C, the player closed)
    stage_ms: dict[str, float] = field(default_factory=dict)

    def problem(self) -> str | None:
        """Why this run did not track as asked, in one sentence; None when it did."""
        if self.broken:
            return f"{self.ended}; tracked {self.tracked} frames before that"
        if self.stopped:
            return None
        if self.reference_frames and self.frames_read <= self.reference_frames:
            return (f"{self.source} ended during the reference phase ({self.frames_read} frames;"
                    " the background model needs them all without the person)")
        if self.tracked == 0:
            return (f"no person was found in {self.source} in {self.missing} frames after the "
                    f"reference phase (frames {self.reference_frames} on)")
        return None

    def summary(self) -> str:
        return (f"{self.frames_read} frames read, {self.reference_frames} "
                f"reference, {self.tracked} tracked, {self.missing} without a person; "
                f"{self.ended}")


def run_tracking(
    source: VideoSource,
    tracker: Tracker,
    *,
    out: str | Path | None = None,
    debug_video: str | Path | None = None,
    csv: str | Path | None = None,
    on_observation: Callable[[Observation], None] | None = None,
    batch: int = 32,
    realtime: bool = False,
    stop: threading.Event | None = None,
) -> TrackReport:
    """Track `source` to the end (or until `stop` is set); see the module docstring.

    Outputs (each optional): the .bap `out`, the `debug_video`, the per-frame measurement
    table `csv` (raw and filtered values, tracker.table), and `on_observation(obs)`.

    `batch` frames are analysed at once (use 1 for a camera: lowest latency). `realtime`
    paces a file at its own frame rate (for the live player).
    """
    from snhc.content.bap import BapWriter
    from snhc.tracker.baps import NBAPS_OUT

    report = TrackReport(source.name, source.fps)
    writer = BapWriter(out, "snhc_head", source.fps, NBAPS_OUT,
                       comments=(f"head BAPs tracked from {source.name}",)) if out else None
    debug = None
    if debug_video:
        from snhc.tracker.debug import DebugVideo

        debug = DebugVideo(debug_video, source.fps, tracker.config.size)
        tracker.keep_masks = True
    table = None
    if csv:
        from snhc.tracker.table import MeasurementTable

        table = MeasurementTable(csv)
    batch = 1 if source.is_camera or realtime else max(1, batch)
    started = time.perf_counter()
    capture_s = 0.0
    try:
        while not (stop is not None and stop.is_set()):
            t0 = time.perf_counter()
            frames = source.read_batch(batch)
            capture_s += time.perf_counter() - t0
            if not frames:
                break
            if realtime and not source.is_camera:
                _pace(started, frames[-1].t)
            report.frames_read += len(frames)
            reference = min(tracker.reference_needed, len(frames))
            observations = tracker.process(frames)
            report.reference_frames += reference
            if debug is not None:
                for f in frames[:reference]:
                    debug.write(f, None, "reference")
            t0 = time.perf_counter()
            for frame, obs in zip(frames[reference:], observations, strict=True):
                _record(report, obs)
                if obs.found and writer is not None:
                    writer.write_frame(obs.frame, obs.values, obs.mask)
                if table is not None:
                    table.write(obs)
                if on_observation is not None:
                    on_observation(obs)
                if debug is not None:
                    debug.write(frame, obs, "" if obs.calibrated else "calibrating")
            tracker.timings["bap"] += time.perf_counter() - t0
    except KeyboardInterrupt:
        report.stopped, report.ended = True, "interrupted"
    finally:
        if writer is not None:
            writer.close()
        if debug is not None:
            debug.close()
        if table is not None:
            table.close()
        source.close()
    if stop is not None and stop.is_set():
        report.stopped, report.ended = True, report.ended or "stopped"
    elif not report.ended:
        report.ended, report.broken = source.ended or "", source.broken
    tracker.timings["capture"] += capture_s
    report.stage_ms = tracker.stage_ms()
    if report.frames_read:
        report.stage_ms["capture"] = 1e3 * capture_s / report.frames_read
    return report


def _record(report: TrackReport, obs: Observation) -> None:
    if obs.found:
        report.tracked += 1
        if report.first_found is None:
            report.first_found = obs.frame
    else:
        report.missing += 1


def _pace(started: float, t: float) -> None:
    """Sleep until the frame's timestamp has come (a file played at its own speed)."""
    ahead = t - (time.perf_counter() - started)
    if ahead > 0:
        time.sleep(ahead)
