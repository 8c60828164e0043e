"""Frames from a camera or a video file, resized to the analysis size, with real timestamps.

OpenCV's `VideoCapture` is the capture library (it reads cameras by index and every file in
shared/data/video). A source never raises in the middle of a run: when a file is truncated or
a camera disappears it stops and says why in `ended`, so the caller can finish its output.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from snhc.content.errors import ConfigError, SourceError

DEFAULT_SIZE = (160, 120)  # the paper's analysis size (width, height)
MAX_SIDE = 4096  # pixels, either side of the analysis size
MAX_PIXELS = 1920 * 1080  # the analysis size's area: bounds the tracker's memory (~0.7 GB)
PEEK_BYTES = 192 << 20  # frames held to look at the reference phase before tracking


@dataclass(frozen=True)
class Frame:
    index: int  # index of the frame in the source (0-based)
    t: float  # seconds: the container's timestamp for files, the clock for cameras
    image: np.ndarray  # (H, W, 3) uint8 BGR at the analysis size


def parse_size(text: str) -> tuple[int, int]:
    """'160x120' -> (160, 120)."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ConfigError(f"bad size {text!r}: expected WIDTHxHEIGHT, e.g. 160x120") from None
    if w < 16 or h < 16 or w > MAX_SIDE or h > MAX_SIDE:
        raise ConfigError(f"bad size {text!r}: width and height must be within 16..{MAX_SIDE}")
    if w * h > MAX_PIXELS:  # the background model and a batch grow with it
        raise ConfigError(f"bad size {text!r}: {w * h / 1e6:.1f} Mpixels; the tracker analyses "
                          f"at most {MAX_PIXELS / 1e6:.1f} (1920x1080), and the paper's 160x120 "
                          "is the default")
    return w, h


class VideoSource:
    """A video file (path) or a camera (int index), read frame by frame at the analysis size."""

    def __init__(self, spec: str | Path | int, size: tuple[int, int] = DEFAULT_SIZE) -> None:
        self.is_camera = isinstance(spec, int)
        self.name = f"camera {spec}" if isinstance(spec, int) else Path(spec).name
        self.size = size
        if not isinstance(spec, int) and not Path(spec).is_file():
            raise SourceError(f"{spec}: no such video file")
        self._cap = cv2.VideoCapture(spec if isinstance(spec, int) else str(spec))
        if not self._cap.isOpened():
            what = "camera could not be opened (absent or busy)" if self.is_camera else (
                "cannot be decoded as a video")
            raise SourceError(f"{self.name}: {what}")
        fps = self._cap.get(cv2.CAP_PROP_FPS)
        self.fps = float(fps) if fps and 0 < fps < 1000 else 30.0
        count = int(self._cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0)
        self.frame_count: int | None = None if self.is_camera or count <= 0 else count
        self.index = 0  # frames decoded so far (held by `peek` included)
        self.ended: str | None = None  # why reading stopped
        self.broken = False  # True when the stop was not a normal end of file
        self._t0: float | None = None
        # read ahead by `peek` as decoded (index, t, image), resized when delivered by `read`
        self._peeked: list[tuple[int, float, np.ndarray]] = []
        self._hold: tuple[int, int] | None = None  # the size held frames are kept at, if smaller
        self._planned = 0  # the most frames a peek has asked for

    def peek(self, n: int) -> int:
        """Read the next n frames now (fewer if the source ends first) and hold them, decoded,
        for the following reads: a look at the input before anything is written. Returns how
        many are held; `peeked` yields them at the analysis size. n frames of a large video
        are held smaller (`_held_size`), so holding them stays within PEEK_BYTES."""
        while len(self._peeked) < n and (raw := self._grab()) is not None:
            if self._planned < n:  # the first look at this many: how large each may be held
                self._planned = n
                self._hold = self._held_size(n, raw[2])
                self._peeked = [self._shrunk(held) for held in self._peeked]
            self._peeked.append(self._shrunk(raw))
        return min(n, len(self._peeked))

    def _shrunk(self, raw: tuple[int, float, np.ndarray]) -> tuple[int, float, np.ndarray]:
        image = raw[2]
        if self._hold is None or image.shape[1] <= self._hold[0]:
            return raw
        return raw[0], raw[1], cv2.resize(image, self._hold, interpolation=cv2.INTER_AREA)

    def _held_size(self, n: int, image: np.ndarray) -> tuple[int, int] | None:
        """The size n peeked frames like `image` are held at: None (as decoded) where they fit
        in PEEK_BYTES, else scaled down to fit, never below the analysis size (a 1080p video's
        150 reference frames: 890 MiB decoded, 192 MiB held). One line if even that is too much."""
        if n * image.nbytes <= PEEK_BYTES:
            return None
        (h, w), (aw, ah) = image.shape[:2], self.size
        if n * aw * ah * 3 > PEEK_BYTES:
            raise ConfigError(f"looking at {n} frames of {aw}x{ah} first needs "
                              f"{n * aw * ah * 3 / 2**20:,.0f} MiB, more than the "
                              f"{PEEK_BYTES / 2**20:.0f} MiB held for it; use --reference-frames "
                              f"{PEEK_BYTES // (aw * ah * 3)} or fewer, or a smaller --size")
        k = (PEEK_BYTES / (n * image.nbytes)) ** 0.5
        return max(aw, int(w * k)), max(ah, int(h * k))

    @property
    def held(self) -> int:
        """Frames read ahead by `peek` and not delivered yet."""
        return len(self._peeked)

    def peeked(self, n: int | None = None) -> Iterator[Frame]:
        """The held frames (the first n), at the analysis size, one at a time."""
        for index, t, image in self._peeked[:n]:
            yield Frame(index, t, self._resize(image))

    def read(self) -> Frame | None:
        """The next frame, or None when the source ended (see `ended` and `broken`)."""
        raw = self._peeked.pop(0) if self._peeked else self._grab()
        return None if raw is None else Frame(raw[0], raw[1], self._resize(raw[2]))

    def _grab(self) -> tuple[int, float, np.ndarray] | None:
        """The next decoded frame at the source's size, with its index and time."""
        if self.ended is not None:
            return None
        ok, image = self._cap.read()
        if not ok or image is None or image.ndim != 3:
            self._finish()
            return None
        raw = (self.index, self._timestamp(), image)
        self.index += 1
        return raw

    def __iter__(self) -> Iterator[Frame]:
        while (frame := self.read()) is not None:
            yield frame

    def read_batch(self, n: int) -> list[Frame]:
        """Up to n frames (fewer at the end)."""
        out: list[Frame] = []
        while len(out) < n and (frame := self.read()) is not None:
            out.append(frame)
        return out

    def skip(self, n: int) -> None:
        """Drop the next n frames (decoded, not analysed) to start later in a file."""
        for _ in range(n):
            if self.ended is not None or not self._cap.grab():
                self._finish()
                return
            self.index += 1

    def close(self) -> None:
        self._cap.release()

    def _timestamp(self) -> float:
        if self.is_camera:
            now = time.monotonic()
            self._t0 = now if self._t0 is None else self._t0
            return now - self._t0
        msec = self._cap.get(cv2.CAP_PROP_POS_MSEC)
        return msec / 1000.0 if msec >= 0 else self.index / self.fps

    def _resize(self, image: np.ndarray) -> np.ndarray:
        h, w = image.shape[:2]
        if (w, h) == self.size:
            return np.ascontiguousarray(image)
        return cv2.resize(image, self.size, interpolation=cv2.INTER_AREA)

    def _finish(self) -> None:
        if self.is_camera:
            self.ended, self.broken = f"{self.name} stopped delivering frames", True
        elif self.frame_count and self.index < self.frame_count:
            self.ended = (f"{self.name}: video ended early after {self.index} of "
                          f"{self.frame_count} frames (truncated or corrupt)")
            self.broken = True
        elif self.index == 0:
            self.ended, self.broken = f"{self.name}: no frame could be decoded", True
        else:
            self.ended = f"{self.name}: end of video after {self.index} frames"
