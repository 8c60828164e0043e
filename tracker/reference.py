"""Is the reference phase an empty, still scene? The check before the background method trusts it.

The background method learns the scene from its first frames, so a person in them (sitting at
the desk, as a webcam user does) becomes background and the tracker then reports nonsense.
Two cues, both on thumbnails at most `CHECK_WIDTH` pixels wide:

- movement: where something moved during the phase, the pixels' spread over time is far above
  the sensor's noise (about 1 grey level in the real clips). Pixels spreading more than
  `MOVING_STD` grey levels that form a region of at least `min_area` of the frame (the same
  block-grid regions the tracker uses) mean the phase is not still; the frames that differ
  from the phase's median inside that region are the frames named.
- a face: the face method's detector, run by the caller (`snhc.tracker.method`) on some of
  the frames, gives those in which it found a face; one in at least `FACE_SHARE` of the
  frames looked at counts (a person sitting too still to move the pixels).

Measured (first 150 frames, 160x120): the empty Wallflower room and the composite's reference
have no moving region (0.09% of pixels spread over 6 levels, scattered); the webcam clips have
one of 6% (cap12_edit, the most still), 47% (franck) and 49% (capture4) of the frame.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import cv2
import numpy as np
import torch

from snhc.tracker.capture import Frame
from snhc.tracker.regions import person_region

CHECK_WIDTH = 160  # pixels: the check runs on thumbnails (its thresholds were measured there)
MOVING_STD = 6.0  # grey levels of spread over the phase that only movement (or light) makes
FRAME_SHARE = 0.1  # a frame "moved" when this share of the moving region differs from median
FACE_SHARE = 0.5  # a face in this share of the reference frames means a person is there


@dataclass
class ReferenceReport:
    """What the reference frames show. Frame numbers are the source's."""

    frames: list[int]  # the reference frames checked
    region: float = 0.0  # the moving region, fraction of the frame (0: none)
    region_at: tuple[float, float] = (0.5, 0.5)  # its centre, fractions of width and height
    moving: list[int] = field(default_factory=list)  # frames that differ inside the region
    faces: list[int] = field(default_factory=list)  # frames with a face (the face detector)
    faces_of: int = 0  # how many frames the face detector looked at

    @property
    def still(self) -> bool:
        return self.region == 0.0

    @property
    def has_face(self) -> bool:
        return len(self.faces) >= FACE_SHARE * self.faces_of > 0

    @property
    def empty(self) -> bool:
        """An empty, still scene: what the background method needs."""
        return self.still and not self.has_face

    def span(self) -> str:
        return _span(self.frames)

    def seen(self) -> str:
        """What was seen in which frames, as a clause; '' for an empty scene."""
        parts = []
        if not self.still:
            moving = self.moving or self.frames
            x, y = self.region_at
            parts.append(f"something moved in {len(moving)} of them ({_span(moving)}; a region "
                         f"of {100 * self.region:.0f}% of the frame around {_place(x, y)})")
        if self.has_face:
            parts.append(f"a face was found in {len(self.faces)} of the {self.faces_of} "
                         f"looked at ({_span(self.faces)})")
        return " and ".join(parts)

    def problem(self) -> str | None:
        """Why the background method cannot use these frames, with what to do; None if it can."""
        if self.empty:
            return None
        n = len(self.frames)
        return (f"the reference frames {self.span()} are not an empty, still scene: "
                f"{self.seen()}; step out of view for the first {n} frames, start where the scene "
                f"is empty with --start FRAME, or use --method face")


def thumbnail(image: np.ndarray) -> np.ndarray:
    """An (H, W, 3) uint8 frame reduced to at most CHECK_WIDTH pixels wide."""
    h, w = image.shape[:2]
    if w <= CHECK_WIDTH:
        return image
    size = (CHECK_WIDTH, max(1, round(h * CHECK_WIDTH / w)))
    return cv2.resize(image, size, interpolation=cv2.INTER_AREA)


def check_reference(frames: Iterable[Frame], min_area: float) -> ReferenceReport:
    """Check the reference `frames` for movement (see the module docstring); the caller
    adds the face detector's findings. Only thumbnails are kept."""
    indices, thumbs = [], []
    for f in frames:
        indices.append(f.index)
        thumbs.append(thumbnail(f.image))
    report = ReferenceReport(indices)
    if len(thumbs) < 2:
        return report
    with torch.inference_mode():
        x8 = torch.from_numpy(np.stack(thumbs))
        x = x8.float()
        spread = x.std(0).amax(-1)  # (h, w): the largest channel's spread over the phase
        regions = person_region((spread > MOVING_STD)[None], min_area)
        if not bool(regions.found[0]):
            return report
        inside = regions.covered[0]
        h, w = inside.shape
        report.region = float(regions.area[0]) / (h * w)  # its moving pixels
        ys, xs = inside.nonzero(as_tuple=True)
        report.region_at = (float(xs.float().mean()) / w, float(ys.float().mean()) / h)
        median = x8.median(0).values.float()
        differs = ((x - median).abs().amax(-1) > MOVING_STD) & inside
        share = differs.flatten(1).sum(1).float() / float(inside.sum())
        report.moving = [i for i, s in zip(indices, share.tolist(), strict=True)
                         if s >= FRAME_SHARE]
    return report


def _place(x: float, y: float) -> str:
    """'the centre', 'the top left', ... for a point given as fractions of the frame."""
    col = "left" if x < 1 / 3 else "right" if x > 2 / 3 else ""
    row = "top" if y < 1 / 3 else "bottom" if y > 2 / 3 else ""
    return f"the {row} {col}".replace("  ", " ").strip() if row or col else "the centre"


def _span(frames: list[int]) -> str:
    """'3-20' for a run, '3-20, 45-149' for two, '3-149' (first-last) beyond that."""
    if not frames:
        return "none"
    runs: list[list[int]] = []
    for f in frames:
        if runs and f == runs[-1][1] + 1:
            runs[-1][1] = f
        else:
            runs.append([f, f])
    if len(runs) > 2:
        runs = [[frames[0], frames[-1]]]
    return ", ".join(f"{a}-{b}" if a != b else f"{a}" for a, b in runs)
