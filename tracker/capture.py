"""Frames from a camera or a video file, scaled to the analysis size, with real timestamps.

OpenCV's `VideoCapture` is the capture library (it reads cameras by index and every file in
shared/data/video). A source never raises in the middle of a run: when a file is truncated or
a camera disappears it stops and says why in `ended`, so the caller can finish its output.

The analysis size bounds the frame's long side and the aspect ratio is always the input's
(`analysis_size`): with the size 320x240 a 640x480 webcam gives 320x240, a 1920x1080 one
320x180, a 720x1280 phone video 180x320 and a 512x512 crop 320x320. (Squashing every frame to
320x240 made a portrait face 2.4 times too wide, and no face detector finds that.)
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from snhc.content.errors import ConfigError, SourceError
from snhc.tracker.devices import device_name, is_device, open_camera

DEFAULT_SIZE = (160, 120)  # the paper's analysis size (width, height): a long side of 160
MAX_SIDE = 4096  # pixels, either side of the analysis size
MAX_PIXELS = 1920 * 1080  # the analysis size's area: bounds the tracker's memory (~0.7 GB)
PEEK_BYTES = 192 << 20  # frames held to look at the reference phase before tracking


Raw = tuple[int, float, np.ndarray, float]  # index, t, image as decoded, captured


@dataclass(frozen=True)
class Frame:
    index: int  # index of the frame in the source (0-based)
    t: float  # seconds: the container's timestamp for files, the clock for cameras
    image: np.ndarray  # (H, W, 3) uint8 BGR at the analysis size
    captured: float = 0.0  # time.perf_counter() when the frame arrived (its latency's start)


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


def analysis_size(frame: tuple[int, int], size: tuple[int, int]) -> tuple[int, int]:
    """The (width, height) a frame of `frame` (width, height) is analysed at: its long side
    scaled to the long side of `size`, the aspect ratio kept, at most MAX_PIXELS pixels."""
    fw, fh = frame
    scale = max(size) / max(fw, fh)
    w, h = max(1, round(fw * scale)), max(1, round(fh * scale))
    if w * h > MAX_PIXELS:  # as large as the pixel budget allows
        scale = (MAX_PIXELS / (fw * fh)) ** 0.5
        w, h = max(1, math.floor(fw * scale)), max(1, math.floor(fh * scale))
    return w, h


def resize(image: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """`image` at `size` (width, height): area-averaged when it shrinks, bilinear when it
    grows (a small webcam frame enlarged for the face detector)."""
    h, w = image.shape[:2]
    if (w, h) == size:
        return np.ascontiguousarray(image)
    shrink = size[0] * size[1] < w * h
    return cv2.resize(image, size, interpolation=cv2.INTER_AREA if shrink else cv2.INTER_LINEAR)


class VideoSource:
    """A video file (path) or a camera (an index or /dev/videoN), read frame by frame at the
    analysis size: `size` bounds the long side (`analysis_size`); `frame_size` is the size
    delivered.

    `realtime` makes a file stand in for a camera: frame k arrives k / fps after the first,
    and when the reader falls behind the frames whose time has passed are dropped, as a
    camera drops them. `dropped` counts those (for a camera: the frames it gave while the
    reader was busy, from the gaps between the frames read)."""

    def __init__(self, spec: str | Path | int, size: tuple[int, int] = DEFAULT_SIZE, *,
                 realtime: bool = False) -> None:
        self.is_camera = is_device(spec)
        camera = spec if isinstance(spec, int) else str(spec)
        path = Path(str(spec))
        self.name = device_name(camera) if self.is_camera else path.name
        self.size = size
        self.input_size: tuple[int, int] | None = None  # the decoded frames' (w, h)
        if self.is_camera:  # one line within 2 s for a missing or busy camera (devices.py)
            self._cap = open_camera(cv2, camera)
        elif not path.is_file():
            raise SourceError(f"{spec}: no such video file")
        else:
            self._cap = cv2.VideoCapture(str(path))
            if not self._cap.isOpened():
                raise SourceError(f"{self.name}: cannot be decoded as a video")
        fps = self._cap.get(cv2.CAP_PROP_FPS)
        self.fps = float(fps) if fps and 0 < fps < 1000 else 30.0
        count = int(self._cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0)
        self.frame_count: int | None = None if self.is_camera or count <= 0 else count
        self.index = 0  # frames decoded so far (held by `peek` included)
        self.ended: str | None = None  # why reading stopped
        self.broken = False  # True when the stop was not a normal end of file
        self._t0: float | None = None
        self.realtime = realtime and not self.is_camera
        self.dropped = 0  # frames dropped because the reader was behind (see the class doc)
        self._clock: tuple[float, int] | None = None  # (wall time, index) of the first read
        self._last: float | None = None  # when the previous camera frame came
        self._arrived: deque[tuple[int, float]] = deque(maxlen=64)  # (index, captured)
        # read ahead by `peek` as decoded (index, t, image, captured), resized by `read`
        self._peeked: list[Raw] = []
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

    def _shrunk(self, raw: Raw) -> Raw:
        image = raw[2]
        if self._hold is None or image.shape[1] <= self._hold[0]:
            return raw
        return raw[0], raw[1], cv2.resize(image, self._hold, interpolation=cv2.INTER_AREA), raw[3]

    def _held_size(self, n: int, image: np.ndarray) -> tuple[int, int] | None:
        """The size n peeked frames like `image` are held at: None (as decoded) where they fit
        in PEEK_BYTES, else scaled down to fit, never below the analysis size (a 1080p video's
        150 reference frames: 890 MiB decoded, 192 MiB held). One line if even that is too much."""
        if n * image.nbytes <= PEEK_BYTES:
            return None
        h, w = image.shape[:2]
        aw, ah = analysis_size((w, h), self.size)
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
        for index, t, image, captured in self._peeked[:n]:
            yield Frame(index, t, self._resize(image), captured)

    def read(self) -> Frame | None:
        """The next frame, or None when the source ended (see `ended` and `broken`)."""
        raw = self._peeked.pop(0) if self._peeked else self._grab()
        if raw is None:
            return None
        self._arrived.append((raw[0], raw[3]))
        return Frame(raw[0], raw[1], self._resize(raw[2]), raw[3])

    def captured_at(self, index: int) -> float | None:
        """When frame `index` (one of the last few delivered) arrived, or None."""
        return next((at for i, at in reversed(self._arrived) if i == index), None)

    def _grab(self) -> Raw | None:
        """The next decoded frame at the source's size, with its index, time and arrival."""
        if self.ended is not None:
            return None
        if self.realtime:
            self._keep_time()
        began = time.perf_counter()
        ok, image = self._cap.read()
        if not ok or image is None or image.ndim != 3:
            self._finish()
            return None
        captured = time.perf_counter()
        if self.is_camera:
            self._count_missed(began, captured)
        raw = (self.index, self._timestamp(), image, captured)
        if self.input_size is None:
            self.input_size = (image.shape[1], image.shape[0])
        self.index += 1
        return raw

    def _keep_time(self) -> None:
        """A file standing in for a camera: wait until the next frame is due; when it is a
        frame or more late, drop (decode, not deliver) the frames whose time has passed."""
        now = time.perf_counter()
        if self._clock is None:
            self._clock = (now, self.index)
        wall, first = self._clock
        late = now - (wall + (self.index - first) / self.fps)
        if late >= 1.0 / self.fps:
            behind = int(late * self.fps)
            before = self.index
            self.skip(behind)
            self.dropped += self.index - before
        due = wall + (self.index - first) / self.fps
        if due > time.perf_counter():
            time.sleep(due - time.perf_counter())

    def _count_missed(self, began: float, captured: float) -> None:
        """A camera: a frame that was already waiting (the read did not wait) after a gap of
        more than one period means the camera gave frames the reader had no time for. (A
        camera slower than its rate makes the read wait: nothing is counted then.)"""
        period = 1.0 / self.fps
        if self._last is not None and captured - began < 0.25 * period:
            self.dropped += max(0, round((captured - self._last) / period) - 1)
        self._last = captured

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

    @property
    def frame_size(self) -> tuple[int, int]:
        """(width, height) of the frames delivered: the input's shape at the analysis size
        (known once a frame is decoded: `peek(1)`; before that, `size`)."""
        if self.input_size is None:
            return self.size
        return analysis_size(self.input_size, self.size)

    def _resize(self, image: np.ndarray) -> np.ndarray:
        return resize(image, self.frame_size)  # every frame at the first one's shape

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
