"""Find a face: dlib's built-in HOG frontal-face detector (it ships inside the `dlib-bin`
wheel; nothing is downloaded at run time).

Two uses. `detect_face` searches a whole frame: when the face method starts, and again once
it has lost the face. The frame's border is replicated by a quarter of its width first, so a
face cut by the frame's edge (a close-up, someone leaning in) is still found, and a frame
whose face is smaller than the detector's 80-pixel window is searched again enlarged.
`face_in_crop` looks in the upright, scaled crop of a tracked face (tracker.face_landmarks):
it says whether a face is still there, every frame, for the price of one pyramid level.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import cv2
import numpy as np

MIN_SCORE = 0.0  # dlib's detection threshold (its default) for a whole frame
PAD = 0.25  # replicated border around a searched frame, in frame widths
ENLARGE = 2  # a frame with no face found is searched again this much larger (small faces)
CROP_SCORE = -0.5  # a lower threshold in a tracked face's crop: a face is expected there
CROP_REACH = 0.4  # a box in the crop further than this (in boxes) from its centre is not it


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
    """Whether the detector's wheel (dlib-bin, the `tracker` extra) is installed."""
    try:
        _detector()
    except ImportError:
        return False
    return True


@cache
def _detector():
    import dlib  # its names live in a compiled module pyright cannot read: hence the ignores

    return dlib.get_frontal_face_detector()  # pyright: ignore[reportAttributeAccessIssue]


# The start of the built-in detector's saved form (dlib 19-20): object_detector version 2,
# scan_fhog_pyramid version 1, its empty feature array (max size 0, size 0), cell 8, padding 0,
# window 80x80, then the scanner's max_pyramid_levels, 1000 (dlib's integers: a byte count,
# then the bytes, little-endian).
_SAVED_HEAD = bytes.fromhex("0102" "0101" "0100" "0100" "0108" "0100" "0150" "0150")
_ALL_LEVELS, _ONE_LEVEL = bytes.fromhex("02e803"), bytes.fromhex("0101")


@cache
def _crop_detector():
    """The same detector scanning the image's own scale only. In a tracked face's crop the
    face's size is known (the crop is scaled to it), so the smaller levels of dlib's image
    pyramid (5/6 each, for bigger faces) are most of the run for boxes that are not wanted.
    dlib's Python API cannot set the scanner's pyramid depth, its saved form can: the built-in
    detector is saved, that one number changed, and the copy loaded. A dlib whose saved form
    starts otherwise, or no writable temporary folder, keeps the whole pyramid (the same boxes
    at this scale, only slower)."""
    import dlib

    full = _detector()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "frontal.svm"
            full.save(str(path))
            saved = path.read_bytes()
            head = _SAVED_HEAD + _ALL_LEVELS
            if not saved.startswith(head):
                return full
            path.write_bytes(_SAVED_HEAD + _ONE_LEVEL + saved[len(head):])
            return dlib.fhog_object_detector(str(path))  # pyright: ignore[reportAttributeAccessIssue]
    except (OSError, RuntimeError):  # dlib reports a file it cannot write as RuntimeError
        return full


def grey(image: np.ndarray) -> np.ndarray:
    """(H, W) uint8 grey of a (H, W, 3) BGR frame (a grey frame is returned as it is)."""
    return image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)


def detect_face(image: np.ndarray, enlarge: bool = True) -> Box | None:
    """The most confident frontal face in a BGR or grey frame, or None. The frame's border
    is replicated by `PAD` of its width (a face cut by the edge is found); with `enlarge`, a
    frame without a face is searched again `ENLARGE` times larger (faces under 80 px)."""
    g = grey(image)
    pad = math.ceil(PAD * g.shape[1])
    padded = cv2.copyMakeBorder(g, pad, pad, pad, pad, cv2.BORDER_REPLICATE)
    for zoom in (1, ENLARGE) if enlarge else (1,):
        scan = padded if zoom == 1 else cv2.resize(padded, None, fx=zoom, fy=zoom,
                                                   interpolation=cv2.INTER_LINEAR)
        boxes, scores, _ = _detector().run(scan, 0, MIN_SCORE)
        if boxes:
            best = int(np.argmax(scores))
            r = boxes[best]
            return Box(r.left() / zoom - pad, r.top() / zoom - pad, (r.right() + 1) / zoom - pad,
                       (r.bottom() + 1) / zoom - pad, float(scores[best]))
    return None


def face_near(crop: np.ndarray) -> tuple[float, float, float, float] | None:
    """The most confident face in a crop where one is expected, at any of the detector's
    scales (its whole pyramid): (x0, y0, x1, y1) in crop pixels, or None."""
    boxes, scores, _ = _detector().run(crop, 0, CROP_SCORE)
    if not boxes:
        return None
    r = boxes[int(np.argmax(scores))]
    return float(r.left()), float(r.top()), float(r.right() + 1), float(r.bottom() + 1)


def face_in_crop(crop: np.ndarray, box: float) -> tuple[float, tuple[float, float]] | None:
    """The detector's best face near the centre of a (side, side) crop cut for a face box of
    `box` pixels: (score, box centre in crop pixels), or None when it sees no face there."""
    boxes, scores, _ = _crop_detector().run(crop, 0, CROP_SCORE)
    c, best = crop.shape[0] / 2, None
    for r, score in zip(boxes, scores, strict=True):
        x, y = (r.left() + r.right() + 1) / 2, (r.top() + r.bottom() + 1) / 2
        if math.hypot(x - c, y - c) <= CROP_REACH * box and (best is None or score > best[0]):
            best = (float(score), (x, y))
    return best
