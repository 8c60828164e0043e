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


def sized_for(choice: Choice, config: TrackerConfig, source: VideoSource,
              own_size: bool = True) -> TrackerConfig:
    """`config` at the size `source` delivers its frames (those it holds and those still to
    come): the long side of the chosen method's own size (`own_size`: none was asked for) or
    of `config.size`, the aspect ratio the input's (capture.analysis_size)."""
    source.size = method_size(choice.method) if own_size else config.size
    return dataclasses.replace(config, size=source.frame_size)


def face_tracker_class() -> type | None:
    """The face method's tracker, or None where it is not installed (dlib-bin and the
    landmark model's face_recognition_models: the `tracker` extra)."""
    try:
        from snhc.tracker.face import FaceTracker
        from snhc.tracker.face_detect import available
        from snhc.tracker.face_landmarks import model_path

        model_path()
    except ImportError:
        return None
    return FaceTracker if available() else None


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


FACE_FIRST = 15  # frames (half a second at 30 fps) live `auto` looks for a face in first
FACE_FIRST_STEP = 3


def face_first(source: VideoSource, config: TrackerConfig) -> Choice | None:
    """Live `auto`: the face method at once when a face is in view in the first FACE_FIRST
    frames (every FACE_FIRST_STEP-th looked at, a face in at least two of them); None when
    there is none (or the face method is not installed): then the empty scene is learned and
    `choose_method` decides. The frames looked at are held, and tracked."""
    held = source.peek(FACE_FIRST)
    if held == 0 or face_tracker_class() is None:
        return None
    looked = itertools.islice(source.peeked(held), 0, None, FACE_FIRST_STEP)
    found = face_frames(looked, config)
    if len(found) < min(2, len(range(0, held, FACE_FIRST_STEP))):
        return None
    return Choice("face", f"a face is in view from the start: frames {found[0]}-{found[-1]}")


def face_frames(frames: Iterable[Frame], config: TrackerConfig) -> list[int]:
    """The frames among `frames` in which the face method's detector finds a face, looked for
    on thumbnails (`reference.thumbnail`): the check's cost does not grow with --size."""
    try:
        from snhc.tracker.face_detect import detect_face
    except ImportError:
        return []
    return [frame.index for frame in frames if detect_face(thumbnail(frame.image)) is not None]


def make_tracker(choice: Choice, config: TrackerConfig, keep_masks: bool = False) -> Tracker:
    """The tracker for `choice` (the face method's has the same interface as `Tracker`)."""
    if choice.method == "face":
        cls = face_tracker_class()
        if cls is None:
            raise ConfigError("the face method is not installed in this snhc (it needs dlib-bin "
                              "and face_recognition_models: pip install -e '.[tracker]'); use "
                              "--method background on an empty scene")
        tracker = cls(config)
        if keep_masks:
            tracker.keep_masks = True
        return tracker
    from snhc.tracker.pipeline import Tracker

    return Tracker(config, keep_masks=keep_masks)
