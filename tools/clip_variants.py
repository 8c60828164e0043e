"""Real clips in other shapes and motions, for the tracker's evaluation and tests.

The same footage, so the same reference angles (reference/NAME.ref.csv: a crop, a scale, a
zoom or a shift about a point does not turn the head): a phone's portrait video, a square
crop and HD webcams (`SHAPES`: a crop of that aspect ratio around the face, scaled), a person
leaning in (`lean`: zoomed about the face, fast), a face leaving the frame (`leave`: the
picture moved sideways until the face is half out). Written with OpenCV (Motion JPEG) into a
folder the caller owns, never into the project.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np

SHAPES = {  # name: (width, height)
    "portrait 720x1280": (720, 1280),
    "square 720x720": (720, 720),
    "HD 1280x720": (1280, 720),
    "full HD 1920x1080": (1920, 1080),
}
LEAN_ZOOM = 2.5  # leaning in: the face grows to this many times its size...
LEAN_PERIOD = 3.0  # ...and back, every this many seconds (up to 5% a frame at 30 fps)
LEAVE_PERIOD = 6.0  # leaving: out to half the face past the edge and back in this time

Transform = Callable[[int, float, np.ndarray], np.ndarray]  # (index, t, BGR) -> BGR


def face_centre(reference: Path) -> tuple[float, float]:
    """The median face centre (mp_cx, mp_cy: source pixels) of a reference CSV."""
    with open(reference) as fh:
        rows = [r for r in csv.DictReader(fh) if r["mp_found"] == "1"]
    return (float(np.median([float(r["mp_cx"]) for r in rows])),
            float(np.median([float(r["mp_cy"]) for r in rows])))


def first_frame(src: Path) -> np.ndarray:
    """The first decoded frame of a video (BGR)."""
    cap = cv2.VideoCapture(str(src))
    ok, image = cap.read()
    cap.release()
    if not ok:
        raise ValueError(f"{src}: no frame could be decoded")
    return image


def reshaped(size: tuple[int, int], centre: tuple[float, float]) -> Transform:
    """The largest crop of `size`'s aspect ratio around `centre` (kept inside the frame),
    scaled to `size`."""
    def apply(index: int, t: float, image: np.ndarray) -> np.ndarray:
        h, w = image.shape[:2]
        aspect = size[0] / size[1]
        cw, ch = (round(h * aspect), h) if aspect < w / h else (w, round(w / aspect))
        x0 = int(np.clip(round(centre[0] - cw / 2), 0, w - cw))
        y0 = int(np.clip(round(centre[1] - ch / 2), 0, h - ch))
        return cv2.resize(image[y0 : y0 + ch, x0 : x0 + cw], size,
                          interpolation=cv2.INTER_AREA if cw > size[0] else cv2.INTER_CUBIC)

    return apply


def lean(centre: tuple[float, float], zoom: float = LEAN_ZOOM,
         period: float = LEAN_PERIOD) -> Transform:
    """The frame zoomed about `centre` by 1 .. `zoom` and back every `period` seconds: the
    face grows past the frame's edges as someone leaning towards the camera does."""
    def apply(index: int, t: float, image: np.ndarray) -> np.ndarray:
        z = 1 + (zoom - 1) * (0.5 - 0.5 * math.cos(2 * math.pi * t / period))
        m = cv2.getRotationMatrix2D(centre, 0.0, z)
        h, w = image.shape[:2]
        return cv2.warpAffine(image, m, (w, h), flags=cv2.INTER_LINEAR)

    return apply


def leave(centre: tuple[float, float], face: float, period: float = LEAVE_PERIOD) -> Transform:
    """The picture moved sideways until the face (`face` px wide, centred at `centre`) is
    half past the frame's left edge, and back, every `period` seconds."""
    def apply(index: int, t: float, image: np.ndarray) -> np.ndarray:
        reach = centre[0] + 0.1 * face  # the face's centre a tenth of a face past the edge
        dx = -reach * (0.5 - 0.5 * math.cos(2 * math.pi * t / period))
        h, w = image.shape[:2]
        m = np.array([[1.0, 0.0, dx], [0.0, 1.0, 0.0]], np.float32)
        return cv2.warpAffine(image, m, (w, h), flags=cv2.INTER_LINEAR)

    return apply


def write_variant(src: Path, dst: Path, transform: Transform, frames: int | None = None) -> Path:
    """`src`'s frames (the first `frames`) through `transform` into `dst` (Motion JPEG .avi,
    quality 95, the source's frame rate)."""
    cap = cv2.VideoCapture(str(src))
    fps = cap.get(cv2.CAP_PROP_FPS) or 30.0
    out = None
    index = 0
    while frames is None or index < frames:
        ok, image = cap.read()
        if not ok:
            break
        image = transform(index, index / fps, image)
        if out is None:
            h, w = image.shape[:2]
            out = cv2.VideoWriter(str(dst), cv2.VideoWriter.fourcc(*"MJPG"), fps, (w, h))
            out.set(cv2.VIDEOWRITER_PROP_QUALITY, 95)
        out.write(image)
        index += 1
    cap.release()
    if out is not None:
        out.release()
    return dst
