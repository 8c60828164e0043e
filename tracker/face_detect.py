"""Find a face once: dlib's built-in HOG frontal-face detector (it ships inside the `dlib-bin`
wheel; nothing is downloaded at run time).

The face method runs it on the whole first frame and again whenever it has lost the face;
between those the face is followed by its colour (tracker.face), and the detector only looks
in a small upright crop around the tracked face (`locate_face`): where it puts the box tells
where the eyes, nose and mouth are, which the turn and nod measures compare with the colour
moments, and in the same crop the image moments of the mouth's dark pixels say where the mouth
sits below the box's centre. dlib's detector looks for faces of at least 80x80 pixels, so small
frames are enlarged to `DETECT_WIDTH` first, and crops are scaled so the face is `CROP_FACE`
pixels wide.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import NamedTuple

import cv2
import numpy as np

DETECT_WIDTH = 320  # frames narrower than this are enlarged before detection
MIN_SCORE = 0.0  # dlib's detection threshold (its default)
CROP_FACE = 76  # face width in the crop, pixels: about the detector's boxes (73 px)
CROP_SIDE = 1.6  # crop side in face widths
CROP_SCORE = -0.5  # a lower threshold inside the crop: a face is known to be there
# the mouth band below the box's centre: v from, v to, |u| up to (face widths); lower, it takes
# in the chin, which a talking jaw moves (franck's nod r 0.67 -> 0.60 reaching to 0.7)
MOUTH_BAND = (0.2, 0.6, 0.3)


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
    """The same detector scanning the image's own scale only. Around a tracked face its size is
    known (the crop is scaled to it), so the smaller levels of dlib's image pyramid (5/6 each,
    for bigger faces) are most of the run (on a 122 px crop: 1.7 ms, one level 0.45) for boxes
    that are not wanted. dlib's Python API cannot set the scanner's pyramid depth, its saved
    form can: the built-in detector is saved, that one number changed, and the copy loaded. A
    dlib whose saved form starts otherwise, or no writable temporary folder, keeps the whole
    pyramid (the same boxes at this scale, only slower)."""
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


class Located(NamedTuple):
    """Where the detector puts a tracked face (`locate_face`)."""

    x: float  # the box's centre, in the frame's pixels
    y: float
    mouth: float  # the mouth's dark pixels' centroid under the box's centre (face widths; or NaN)


def locate_face(grey: np.ndarray, cx: float, cy: float, roll: float, width: float,
                shift: tuple[float, float] = (0.0, 0.0)) -> Located | None:
    """The detector's face box near a tracked face: centre (cx, cy), clockwise roll (rad) and
    width (px). The detector runs on a crop around it turned upright (a frontal detector misses
    tilted faces); None when it finds no face there."""
    zoom = CROP_FACE / width
    side = round(CROP_SIDE * CROP_FACE)
    m = cv2.getRotationMatrix2D((cx, cy), math.degrees(roll), zoom)
    m[:, 2] += np.array([side / 2 - cx + shift[0], side / 2 - cy + shift[1]])
    crop = cv2.warpAffine(grey, m, (side, side), flags=cv2.INTER_LINEAR,
                          borderMode=cv2.BORDER_REPLICATE)
    boxes, scores, _ = _crop_detector().run(crop, 0, CROP_SCORE)
    best, best_d = None, 0.5 * CROP_FACE  # the box nearest the crop's centre, if near
    for r, _score in zip(boxes, scores, strict=True):
        bx, by = (r.left() + r.right() + 1) / 2, (r.top() + r.bottom() + 1) / 2
        d = math.hypot(bx - side / 2, by - side / 2)
        if d < best_d:
            best, best_d = (bx, by), d
    if best is None:
        return None
    back = cv2.invertAffineTransform(m)
    x, y = back @ np.array([best[0], best[1], 1.0])
    return Located(float(x), float(y), _mouth(crop, best[0], best[1]))


def _mouth(crop: np.ndarray, bx: float, by: float) -> float:
    """How far below the box's centre (bx, by) in the upright crop the mouth lies, in face
    widths: the centroid of the `MOUTH_BAND`'s dark pixels, each weighted by how much darker
    than the band's mean it is (the lips' line, an open mouth, the nostrils' shadow). When
    the head nods down, the mouth rises towards the nose in the image; NaN if nothing is dark
    or the band does not fit in the crop (a cut band would pull the centroid up)."""
    v0, v1, half = MOUTH_BAND
    side = crop.shape[0]
    r0, r1 = round(by + v0 * CROP_FACE), round(by + v1 * CROP_FACE)
    c0, c1 = max(0, round(bx - half * CROP_FACE)), min(side, round(bx + half * CROP_FACE))
    if r0 < 0 or r1 > side:
        return math.nan
    band = crop[r0:r1, c0:c1].astype(np.float32)
    rows = np.maximum(band.mean() - band, 0.0).sum(axis=1)
    total = float(rows.sum())
    if not total > 0.0:
        return math.nan
    return (float(rows @ np.arange(r0, r1)) / total - by) / CROP_FACE
