"""The debug video: the analysed input with the mask, the chosen region, centroids and axes.

Drawn at twice the analysis size (at least 320 px wide) so the overlays stay legible:
foreground pixels outside the chosen region are tinted red (noise, shadows, reflections), the
person's region green; a white cross marks the silhouette centroid with its Eq. 6 axis in
yellow; the head axis (neck point → head centroid, the roll) is cyan. A status line gives
the frame number, phase and the angles.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from snhc.content.outputs import Staged
from snhc.tracker.capture import Frame
from snhc.tracker.pipeline import Observation


class DebugVideo:
    """The annotated frames written through the project's one video writer
    (`snhc.engine.video.open_writer`: H.264 .mp4, .gif, or a folder/ of PNG frames)."""

    def __init__(self, path: str | Path, fps: float, size: tuple[int, int]) -> None:
        from snhc.engine.video import open_writer

        self.path = Path(path)
        self.scale = max(2, math.ceil(320 / size[0]))
        self.scale += self.scale % 2  # an even size: H.264 keeps colour at half resolution
        self.size = (size[0] * self.scale, size[1] * self.scale)
        self._writer = open_writer(path, fps, self.size)

    def write(self, frame: Frame, obs: Observation | None, phase: str = "") -> None:
        bgr = draw(frame, obs, self.scale, phase)
        self._writer.write(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))

    @property
    def staged(self) -> Staged:
        return self._writer.staged

    def finish(self) -> None:
        """Close the staged file (the owner commits or keeps it)."""
        self._writer.finish()

    def close(self) -> None:
        self._writer.close()

    def abort(self) -> None:
        self._writer.abort()


def draw(frame: Frame, obs: Observation | None, scale: int, phase: str = "") -> np.ndarray:
    """The annotated frame (BGR, `scale` times the analysis size)."""
    img = frame.image.astype(np.float32)
    if obs is not None and obs.fg is not None and obs.person is not None:
        noise = obs.fg & ~obs.person
        img[noise] = 0.5 * img[noise] + (0, 0, 128)
        img[obs.person] = 0.5 * img[obs.person] + (0, 110, 0)
    big = cv2.resize(img.astype(np.uint8), None, fx=scale, fy=scale,
                     interpolation=cv2.INTER_NEAREST)
    if obs is not None and obs.found:
        if _finite(obs.cx, obs.cy, obs.theta):  # the face method has no silhouette
            _axis(big, obs.cx, obs.cy, obs.theta, 40, (0, 255, 255), scale)
            _cross(big, obs.cx, obs.cy, (255, 255, 255), scale)
        if _finite(obs.neck_x, obs.neck_y, obs.head_cx, obs.head_cy):
            p, q = _pt(obs.neck_x, obs.neck_y, scale), _pt(obs.head_cx, obs.head_cy, scale)
            cv2.line(big, p, q, (255, 255, 0), 2)
        if obs.points is not None:  # the face method: the eye line and the nose
            (lx, ly), (rx, ry), (nx, ny) = obs.points.tolist()
            cv2.line(big, _pt(lx, ly, scale), _pt(rx, ry, scale), (255, 255, 0), 2)
            _cross(big, nx, ny, (0, 255, 255), scale)
        elif _finite(obs.head_cx, obs.head_cy):
            _cross(big, obs.head_cx, obs.head_cy, (255, 255, 0), scale)
    cv2.putText(big, label(frame.index, obs, phase), (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                (255, 255, 255), 1, cv2.LINE_AA)
    return big


def label(index: int, obs: Observation | None, phase: str = "") -> str:
    """The status line: '45 roll -13.0 turn +19.9 nod -0.7', '3 calibrating roll ...', '100
    holding: lost' (a frame without the face after it was found: the live status's words, not
    'calibrating no person'), '12 no person'."""
    if obs is None:
        return f"{index} {phase}"
    if not obs.found:
        return f"{index} holding: {obs.held_reason}" if obs.held_reason else f"{index} no person"
    turn = math.degrees(obs.turn) if obs.calibrated else float("nan")
    text = f"{index} {phase}".rstrip() + f" roll {math.degrees(obs.roll):+.1f} turn {turn:+.1f}"
    if obs.points is not None and obs.calibrated:
        text += f" nod {math.degrees(obs.nod):+.1f}"
    return text + (f" holding: {obs.held_reason}" if obs.held_reason else "")


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def _pt(x: float, y: float, scale: int) -> tuple[int, int]:
    return int(round((x + 0.5) * scale)), int(round((y + 0.5) * scale))


def _cross(img: np.ndarray, x: float, y: float, color: tuple[int, int, int], scale: int) -> None:
    cv2.drawMarker(img, _pt(x, y, scale), color, cv2.MARKER_CROSS, 4 * scale, 2)


def _axis(img: np.ndarray, x: float, y: float, theta: float, length: float,
          color: tuple[int, int, int], scale: int) -> None:
    dx, dy = length * math.cos(theta), length * math.sin(theta)
    cv2.line(img, _pt(x - dx, y - dy, scale), _pt(x + dx, y + dy, scale), color, 1, cv2.LINE_AA)
