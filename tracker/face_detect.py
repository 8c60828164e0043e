"""Find a face once: dlib's built-in HOG frontal-face detector (it ships inside the `dlib-bin`
wheel; nothing is downloaded at run time).

The face method runs it on the first frame and again whenever it has lost the face; between
detections the face is followed by its colour (tracker.face). dlib's detector looks for faces
of at least 80x80 pixels, so small frames are enlarged to `DETECT_WIDTH` first.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import cv2
import numpy as np

DETECT_WIDTH = 320  # frames narrower than this are enlarged before detection
MIN_SCORE = 0.0  # dlib's detection threshold (its default)


@dataclass(frozen=True)
class Box:
    """A face box in the frame's pixels (x0, y0 inclusive; x1, y1 exclusive)."""

    x0: float
    y0: float
    x1: float
    y1: float
    score: float = 0.0

    @property
    def width(self) -> float:
        return self.x1 - self.x0

    @property
    def centre(self) -> tuple[float, float]:
        return (self.x0 + self.x1) / 2, (self.y0 + self.y1) / 2


def available() -> bool:
    """Whether the detector's wheel (dlib-bin, the `face` extra) is installed."""
    try:
        _detector()
    except ImportError:
        return False
    return True


@cache
def _detector():
    import dlib

    return dlib.get_frontal_face_detector()


def detect_face(image: np.ndarray) -> Box | None:
    """The most confident frontal face in a (H, W, 3) uint8 BGR image, or None."""
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
    zoom = max(1.0, DETECT_WIDTH / grey.shape[1])
    if zoom > 1.0:
        grey = cv2.resize(grey, None, fx=zoom, fy=zoom, interpolation=cv2.INTER_LINEAR)
    boxes, scores, _ = _detector().run(grey, 0, MIN_SCORE)
    if not boxes:
        return None
    best = int(np.argmax(scores))
    r = boxes[best]
    return Box(r.left() / zoom, r.top() / zoom, (r.right() + 1) / zoom, (r.bottom() + 1) / zoom,
               float(scores[best]))
