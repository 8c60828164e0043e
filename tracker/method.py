"""Which method tracks this input: the background method (the paper's, needs an empty scene
first) or the face method (a person in view from the first frame). `--method auto` decides
from the reference phase, before anything is written.

`choose_method` looks at the reference frames (`VideoSource.peek`: they are read now and
tracked again afterwards) with `reference.check_reference`, plus the face method's detector
where it is installed, and returns the choice and why in one line; `make_tracker` builds the
tracker for it.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from snhc.content.errors import ConfigError, SourceError
from snhc.tracker.capture import Frame
from snhc.tracker.reference import ReferenceReport, check_reference, thumbnail

if TYPE_CHECKING:
    from snhc.tracker.capture import VideoSource
    from snhc.tracker.pipeline import Tracker, TrackerConfig

METHODS = ("auto", "background", "face")
FACE_STEP = 5  # the face detector looks at every 5th reference frame (about 1 s for 150)


@dataclass
class Choice:
    method: str  # "background" or "face"
    reason: str  # why, as a clause
    reference: ReferenceReport | None = None  # the check, when the reference phase was read

    def line(self) -> str:
        return f"method: {self.method} ({self.reason})"


def method_size(method: str) -> tuple[int, int]:
    """The analysis size a method is made and evaluated for (when none is asked for)."""
    from snhc.tracker.capture import DEFAULT_SIZE

    if method == "face":
        try:
            from snhc.tracker.face import SIZE
        except ImportError:  # not installed: make_tracker says so in one line
            return DEFAULT_SIZE
        return SIZE
    return DEFAULT_SIZE


def sized_for(choice: Choice, config: TrackerConfig, source: VideoSource) -> TrackerConfig:
    """`config` at the chosen method's own size (when none was asked for); `source` delivers
    the frames it holds and those still to come at that size."""
    config = dataclasses.replace(config, size=method_size(choice.method))
    source.size = config.size
    return config


def face_tracker_class() -> type | None:
    """The face method's tracker, or None where it is not installed."""
    try:
        from snhc.tracker.face import FaceTracker
    except ImportError:
        return None
    return FaceTracker


def choose_method(source: VideoSource, config: TrackerConfig, method: str = "auto") -> Choice:
    """Decide the method for `source` (see the module docstring). Raises SourceError when the
    input cannot be tracked as asked: no frame, too short, or (for `background`) a reference
    phase that is not an empty, still scene."""
    if method not in METHODS:
        raise ConfigError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if not source.peek(1):
        raise SourceError(source.ended or f"{source.name}: no frame could be read")
    if method == "face":
        return Choice("face", "asked for", None)
    n = config.reference_frames
    held = source.peek(n)
    if held < n:
        if method == "background":
            raise SourceError(f"{source.name} ended during the reference phase ({held} "
                              f"of {n} frames; the background model needs them all without "
                              "the person)")
        return Choice("face", f"the input has only {held} frames, fewer than the "
                      f"{n} of a reference phase")
    report = check_reference(source.peeked(n), config.min_area)
    if report.still and face_tracker_class() is not None:  # a person sitting very still?
        looked = itertools.islice(source.peeked(n), 0, None, FACE_STEP)
        report.faces, report.faces_of = face_frames(looked, config), len(range(0, n, FACE_STEP))
    if method == "background":
        if not report.empty:
            raise SourceError(str(report.problem()))
        return Choice("background", f"asked for; the reference frames {report.span()} show an "
                      "empty, still scene", report)
    if report.empty:
        return Choice("background", f"the reference frames {report.span()} show an empty, "
                      "still scene", report)
    return Choice("face", f"the reference frames {report.span()} are not an empty scene: "
                  f"{report.seen()}", report)


def face_frames(frames: Iterable[Frame], config: TrackerConfig, batch: int = 16) -> list[int]:
    """The frames among `frames` in which the face method finds a face, looked for on
    thumbnails (`reference.thumbnail`): the check's cost does not grow with --size."""
    cls = face_tracker_class()
    if cls is None:
        return []
    tracker, found, chunk = None, [], []
    for frame in frames:
        small = thumbnail(frame.image)
        if tracker is None:
            h, w = small.shape[:2]
            tracker = cls(dataclasses.replace(config, size=(w, h)))
        chunk.append(Frame(frame.index, frame.t, small))
        if len(chunk) == batch:
            found += [obs.frame for obs in tracker.process(chunk) if obs.found]
            chunk = []
    if tracker is not None and chunk:
        found += [obs.frame for obs in tracker.process(chunk) if obs.found]
    return found


def make_tracker(choice: Choice, config: TrackerConfig, keep_masks: bool = False) -> Tracker:
    """The tracker for `choice` (the face method's has the same interface as `Tracker`)."""
    if choice.method == "face":
        cls = face_tracker_class()
        if cls is None:
            raise ConfigError("the face method is not installed in this snhc (snhc.tracker.face "
                              "is missing); use --method background on an empty scene")
        tracker = cls(config)
        if keep_masks:
            tracker.keep_masks = True
        return tracker
    from snhc.tracker.pipeline import Tracker

    return Tracker(config, keep_masks=keep_masks)
