"""One tracking run: a source through a tracker into a .bap file, a debug video, a table
and/or a callback (the live source), ending cleanly however the input ends.

Outputs are written under temporary names and renamed at the end (`tracker.outputs`): an
existing file is replaced only by a finished run. Every .bap frame is flushed as it is
written, so a killed run leaves a readable partial file holding every frame tracked so far;
Ctrl-C keeps it under its partial name (`TrackReport.interrupted`). A truncated video or a
camera that disappears ends the run with what was tracked saved. Only frames in which the
person was found are written, each numbered by the index of the video frame it came from;
masked-out frames are simply absent (players hold the last pose).
"""

from __future__ import annotations

import threading
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from snhc.content.errors import OutputError
from snhc.tracker.capture import Frame, VideoSource
from snhc.tracker.outputs import TrackOutputs
from snhc.tracker.pipeline import Observation, Tracker

BATCH_PIXELS = 32 * 640 * 480  # pixels analysed at once: bounds a batch's memory at any size
MEASURED_SHARE = 0.5  # fewer of the frames with a face (person) measured: the run failed
# what to try, by the reason most frames were held for (the face method's held_reason)
ADVICE = {
    "face too close": "sit further from the camera, so the whole face is in view",
    "cut by the frame": "keep the whole face inside the frame, turning the camera to it",
    "lost": "face the camera in good light, with nothing covering the face",
    "jump": "hold the camera still",
}


@dataclass
class TrackReport:
    source: str
    fps: float
    frames_read: int = 0
    reference_frames: int = 0
    tracked: int = 0  # frames with a person (each one written)
    missing: int = 0  # frames after the reference phase without a person
    measured: int = 0  # frames with every measure measured (none held)
    held: int = 0  # frames since the first find with a measure held or no person: the
    #                 output holds the last trusted pose there
    reasons: Counter[str] = field(default_factory=Counter)  # held frames by why ("lost": none)
    held_measures: Counter[str] = field(default_factory=Counter)  # frames held, per measure
    subject: str = "person"  # what the tracker looks for ("face" for the face method)
    measure_names: tuple[str, ...] = ("roll", "turn")  # what it measures
    dropped: int = 0  # frames never analysed: the tracker was slower than the camera
    first_found: int | None = None  # index of the first frame with a person
    ended: str = ""
    broken: bool = False  # the source failed (truncated file, lost camera)
    stopped: bool = False  # stopped from outside (Ctrl-C, the player closed)
    interrupted: bool = False  # Ctrl-C: the outputs were kept under their partial names
    written: list[Path] = field(default_factory=list)  # the files the run left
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
            return (f"no {self.subject} was found in {self.source} in {self.missing} frames "
                    f"after the reference phase (frames {self.reference_frames} on)")
        seen = self.measured + self.held
        if self.measured < MEASURED_SHARE * seen:
            why, n = self.reasons.most_common(1)[0]
            return (f"only {self.measured:,} of the {seen:,} frames since the {self.subject} "
                    f"was found could be measured ({why} in {n:,}); "
                    f"{ADVICE.get(why, 'check the input')}")
        return None

    def summary(self) -> str:
        """'1,008 frames read, 0 reference; measured 1,004 of 1,008 frames, held 4 (cut by
        the frame 4); ENDED' (and the frames dropped while the tracker was behind a camera)."""
        analysed = self.frames_read - self.reference_frames
        line = (f"{self.frames_read:,} frames read, {self.reference_frames:,} reference; "
                f"measured {self.measured:,} of {analysed:,} frames, held {self.held:,}")
        if self.reasons:
            line += " (" + ", ".join(f"{k} {v:,}" for k, v in self.reasons.most_common()) + ")"
        before = analysed - self.measured - self.held
        if before:
            line += f", {before:,} before the {self.subject} was found"
        if self.dropped:
            line += f", {self.dropped:,} dropped while the tracker was behind the camera"
        return f"{line}; {self.ended}"

    def measures(self) -> str:
        """Per measure: 'roll held 2, turn held 4, nod held 4 of 1,008 frames'."""
        analysed = self.frames_read - self.reference_frames
        held = ", ".join(f"{m} held {n:,}" for m, n in self.held_measures.items())
        return f"{held or 'nothing held'} of {analysed:,} frames"


def batch_size(batch: int, size: tuple[int, int]) -> int:
    """`batch`, lowered so a batch holds at most BATCH_PIXELS pixels (at least one frame)."""
    return max(1, min(batch, BATCH_PIXELS // (size[0] * size[1])))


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
    progress: Callable[[int], None] | None = None,
) -> TrackReport:
    """Track `source` to the end (or until `stop` is set); see the module docstring.

    Outputs (each optional): the .bap `out`, the `debug_video`, the per-frame measurement
    table `csv` (raw and filtered values, tracker.table), and `on_observation(obs)`.
    `tracker` is a `Tracker` or any tracker with its interface (the face method's).

    `batch` frames are analysed at once (use 1 for a camera: lowest latency; lowered for
    large frames, `batch_size`). `realtime` analyses one frame at a time as well (the live
    player; a file keeps its own rate when its `VideoSource` is `realtime`). `progress(n)` is
    called with the number of frames read by each step.
    """
    report = TrackReport(source.name, source.fps, subject=getattr(tracker, "subject", "person"),
                         measure_names=getattr(tracker, "measures", ("roll", "turn")))
    outputs = TrackOutputs(source.name, source.fps, tracker.config.size, out, debug_video, csv)
    if outputs.debug is not None and hasattr(tracker, "keep_masks"):
        tracker.keep_masks = True  # the debug video draws the masks
    batch = 1 if source.is_camera or realtime else batch_size(batch, tracker.config.size)
    capture_s = 0.0
    try:
        while not (stop is not None and stop.is_set()):
            t0 = time.perf_counter()
            frames = source.read_batch(batch)
            capture_s += time.perf_counter() - t0
            if not frames:
                break
            t0 = _track_batch(tracker, frames, report, outputs, on_observation)
            _add_time(tracker, "bap", time.perf_counter() - t0)
            if progress is not None:
                progress(len(frames))
    except KeyboardInterrupt:
        report.stopped, report.interrupted, report.ended = True, True, "interrupted"
    except (OSError, OutputError) as exc:  # a full disk, a vanished folder
        report.broken, report.ended = True, f"writing failed ({_reason(exc)})"
    finally:
        failure = outputs.close()
        source.close()
    if failure and not report.ended.startswith("writing failed"):
        report.broken, report.ended = True, f"writing failed ({failure})"
    failed = report.ended.startswith("writing failed")
    report.written = outputs.finish(keep_partial=report.interrupted or failed)
    if stop is not None and stop.is_set():
        report.stopped, report.ended = True, report.ended or "stopped"
    elif not report.ended:
        report.ended, report.broken = source.ended or "", source.broken
    report.dropped = source.dropped
    _add_time(tracker, "capture", capture_s)
    stage_ms = getattr(tracker, "stage_ms", None)
    report.stage_ms = stage_ms() if stage_ms is not None else {}
    if report.frames_read:
        report.stage_ms["capture"] = 1e3 * capture_s / report.frames_read
    return report


def _track_batch(tracker: Any, frames: list[Frame], report: TrackReport,
                 outputs: TrackOutputs, on_observation: Callable | None) -> float:
    """Track one batch into the outputs; returns when the tracking ended (the writing's
    start, for the `bap` stage's time)."""
    report.frames_read += len(frames)
    reference = min(getattr(tracker, "reference_needed", 0), len(frames))
    observations = {obs.frame: obs for obs in tracker.process(frames)}
    report.reference_frames += reference
    t0 = time.perf_counter()
    for k, frame in enumerate(frames):
        obs = observations.get(frame.index)
        if obs is None:
            outputs.write(frame, None, "reference" if k < reference else "")
            continue
        if on_observation is not None:  # first: the live pose does not wait for the files
            on_observation(obs)
        _record(report, obs)
        outputs.write(frame, obs, "" if obs.calibrated else "calibrating")
    return t0


def _reason(exc: Exception) -> str:
    return str(getattr(exc, "strerror", None) or exc)


def _add_time(tracker: Any, stage: str, seconds: float) -> None:
    timings = getattr(tracker, "timings", None)
    if timings is not None:
        timings[stage] = timings.get(stage, 0.0) + seconds


def _record(report: TrackReport, obs: Observation) -> None:
    if obs.found:
        report.tracked += 1
        if report.first_found is None:
            report.first_found = obs.frame
    else:
        report.missing += 1
    if report.first_found is None:
        return  # nothing to hold yet
    flags = {"roll": obs.roll_held, "turn": obs.turn_held, "nod": obs.nod_held}
    held = {m: flags[m] for m in report.measure_names}
    if obs.found and not any(held.values()):
        report.measured += 1
        return
    report.held += 1
    report.reasons[obs.held_reason or "lost"] += 1
    for measure, was in held.items():
        if was or not obs.found:
            report.held_measures[measure] += 1

