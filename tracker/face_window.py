"""The face method's search window and the image moments measured in it, batched in torch.

A window is an ellipse over the face: centre (cx, cy), clockwise roll, and the face's width w
(from the detector); its semi-axes are AXES · w across and along the face, turned by the
roll. Its coordinates in the head's upright frame, in face widths, are

    u = ( cos r · dx + sin r · dy) / w      (towards image-right of the face)
    v = (-sin r · dx + cos r · dy) / w      (down the face)

for dx, dy from the centre. Each measure reads only the batch's reach of the windows (the
box every window of the batch can touch), so its cost follows the face's size, not the frame's.

- `window_moments`: the raw moments of the face probability map inside each window (two
  matrix products, in the box's own coordinates), giving the centroid and the orientation of
  the face (Eq. 5, 6); read back once per pass, the per-window arithmetic is in floats.
- `eye_band`: the dark pixels (eyes, brows) in the band of the face just above its centroid:
  their orientation (the skin's outline leans with a turned or nodding head, the neck, a
  shaded cheek; the eyes lie on the line the reference's roll is measured on) and their
  height in the upper half of the face (they drop in it when the head nods down).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

from snhc.tracker.moments import power_table

AXES = (0.6, 0.75)  # semi-axes (across, along the face) in face widths
EYE_BAND = (-0.3, 0.0, 0.3)  # the eye band: v from, v to, |u| up to (face widths)
_Y = torch.tensor([0.114, 0.587, 0.299])  # BT.601 luma from B, G, R


@dataclass
class Window:
    """The search window: centre (px), clockwise roll (rad), face width (px)."""

    cx: float
    cy: float
    roll: float
    width: float


def window_tensor(windows: list[Window]) -> torch.Tensor:
    """(n, 4) float32 tensor of cx, cy, roll, width."""
    return torch.tensor([[w.cx, w.cy, w.roll, w.width] for w in windows], dtype=torch.float32)


def window_area(width: float) -> float:
    """Pixels inside a window for a face `width` px wide."""
    return math.pi * AXES[0] * AXES[1] * width * width


Box = tuple[int, int, int, int]  # x0, y0, x1, y1 (pixels; x1, y1 exclusive)


class WindowGeometry:
    """Coordinate and power tables for one frame size, and the measures over windows."""

    def __init__(self, size: tuple[int, int]) -> None:
        self.size = size
        w, h = size
        self.xs = torch.arange(w, dtype=torch.float32)
        self.ys = torch.arange(h, dtype=torch.float32)
        # powers 1, c, c² of a box's own coordinates: (W, 3) float32, (3, H) float64
        self.xl, self.ylt = power_table(w), power_table(h, torch.float64).T.contiguous()

    def reach(self, win: torch.Tensor, scale: float) -> Box:
        """The pixels every window of the batch (times `scale`) can touch, in the frame."""
        return self._reach(win.tolist(), scale)

    def face_coords(self, win: torch.Tensor, box: Box) -> tuple[torch.Tensor, torch.Tensor]:
        """(n, h, w) u and v of the box's pixels in each window's upright frame (face widths)."""
        return self._coords(win, box, 1.0, 1.0)

    def _coords(self, win: torch.Tensor, box: Box, a: float,
                b: float) -> tuple[torch.Tensor, torch.Tensor]:
        """(n, h, w) u / a and v / b: the rotation is applied to the box's row and column
        offsets ((n, h) and (n, w), small), so the whole box costs two broadcast adds."""
        x0, y0, x1, y1 = box
        dx = self.xs[x0:x1] - win[:, 0:1]  # (n, w)
        dy = self.ys[y0:y1] - win[:, 1:2]  # (n, h)
        k = win[:, 3:4].reciprocal()
        c, s = torch.cos(win[:, 2:3]) * k, torch.sin(win[:, 2:3]) * k
        u = ((c / a) * dx).unsqueeze(1) + ((s / a) * dy).unsqueeze(2)
        v = ((c / b) * dy).unsqueeze(2) - ((s / b) * dx).unsqueeze(1)
        return u, v

    def inside(self, win: torch.Tensor, scale: float, box: Box | None = None) -> torch.Tensor:
        """(n, h, w) bool: the box's pixels inside each window times `scale` (box: the frame)."""
        u, v = self._coords(win, box or (0, 0, *self.size), AXES[0] * scale, AXES[1] * scale)
        return u.square_().add_(v.square_()) <= 1.0

    def window_moments(self, prob: torch.Tensor, wins: list[list[float]],
                       scale: float) -> list[tuple[float, float, float, float]]:
        """The face probability map (n, H, W) inside each window [cx, cy, roll, width] times
        `scale`: its centroid (px), its roll (the clockwise tilt of its long axis from the
        vertical) and its mass; NaN centroid and roll where the window holds no mass."""
        x0, y0, x1, y1 = box = self._reach(wins, scale)
        a, b = AXES[0] * scale, AXES[1] * scale
        rot = [(cx, cy, math.cos(r) / (a * w), math.sin(r) / (a * w), math.cos(r) / (b * w),
                math.sin(r) / (b * w)) for cx, cy, r, w in wins]
        p = torch.tensor(rot, dtype=torch.float32)
        dx = self.xs[x0:x1] - p[:, 0:1]  # (n, w)
        dy = self.ys[y0:y1] - p[:, 1:2]  # (n, h)
        u = (p[:, 2:3] * dx).unsqueeze(1) + (p[:, 3:4] * dy).unsqueeze(2)
        v = (p[:, 4:5] * dy).unsqueeze(2) - (p[:, 5:6] * dx).unsqueeze(1)
        masked = prob[:, y0:y1, x0:x1] * (u.square_().add_(v.square_()) <= 1.0)
        return [_shape(m, box) for m in self._moments(masked, box).tolist()]

    def _reach(self, wins: list[list[float]], scale: float) -> Box:
        """`reach` for windows given as lists [cx, cy, roll, width]."""
        w, h = self.size
        r = [AXES[1] * scale * win[3] for win in wins]
        lx = min(win[0] - q for win, q in zip(wins, r, strict=True))
        ly = min(win[1] - q for win, q in zip(wins, r, strict=True))
        hx = max(win[0] + q for win, q in zip(wins, r, strict=True))
        hy = max(win[1] + q for win, q in zip(wins, r, strict=True))
        x0, y0 = max(0, min(w - 1, math.floor(lx))), max(0, min(h - 1, math.floor(ly)))
        x1, y1 = max(x0 + 1, min(w, math.ceil(hx) + 1)), max(y0 + 1, min(h, math.ceil(hy) + 1))
        return x0, y0, x1, y1

    def _moments(self, weights: torch.Tensor, box: Box) -> torch.Tensor:
        """(n, h, w) weights over the box -> (n, 3, 3) raw moments M[q, p] = Σ w · x^p · y^q
        in the box's own coordinates (x, y from its corner: small powers, exact in float32)."""
        x0, y0, x1, y1 = box
        rows = (weights @ self.xl[: x1 - x0]).to(torch.float64)  # (n, h, 3)
        return self.ylt[:, : y1 - y0] @ rows

    def eye_band(self, images: torch.Tensor, prob: torch.Tensor,
                 win: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The eye band's dark pixels (darker than the band's mean skin luma, weighted by how
        much: eyes and brows), per window: their major axis's clockwise angle (rad) and how
        far their centroid lies below the centroid of the upper half of the face's map (v,
        face widths; the eyes drop in the face's outline when the head nods down, and the
        upper half leaves the jaw out: a talking mouth does not move it). NaN where the band
        holds nothing darker than its skin."""
        x0, y0, x1, y1 = box = self.reach(win, 1.0)
        u, v = self.face_coords(win, box)
        v0, v1, half = EYE_BAND
        band = ((v >= v0) & (v <= v1) & (u.abs() <= half)).to(torch.float32)
        luma = images[:, y0:y1, x0:x1].to(torch.float32) @ _Y
        face = prob[:, y0:y1, x0:x1]
        skin = band * face
        level = (skin * luma).sum((1, 2)) / skin.sum((1, 2)).clamp_min(1e-6)
        dark = (level.view(-1, 1, 1) - luma).clamp_(min=0) * band
        _, _, theta = _centroid_theta(self._moments(dark, box), box)
        upper = face * ((v < 0) & ((u / AXES[0]) ** 2 + (v / AXES[1]) ** 2 <= 1.0))
        eyes_v = (dark * v).sum((1, 2)) / dark.sum((1, 2))
        upper_v = (upper * v).sum((1, 2)) / upper.sum((1, 2))
        return theta, (eyes_v - upper_v).to(torch.float64)

    def on_edge(self, win: torch.Tensor) -> torch.Tensor:
        """(n,) bool: the window reaches past the frame's edge (the face is cut)."""
        w, h = self.size
        r = AXES[1] * win[:, 3]
        return ((win[:, 0] - r < 0) | (win[:, 0] + r > w) | (win[:, 1] - r < 0)
                | (win[:, 1] + r > h))


def _centroid_theta(m: torch.Tensor, box: Box) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(n, 3, 3) box moments M[q, p] -> centroid (frame px) and the major axis's angle from +x
    towards +y (Eq. 5, 6); an empty box gives NaN (0 / 0)."""
    area = m[:, 0, 0]
    mx, my = m[:, 0, 1] / area, m[:, 1, 0] / area
    mu20, mu02 = m[:, 0, 2] / area - mx * mx, m[:, 2, 0] / area - my * my
    mu11 = m[:, 1, 1] / area - mx * my
    theta = 0.5 * torch.atan2(2 * mu11, mu20 - mu02)
    return mx + box[0], my + box[1], theta


def _shape(m: list[list[float]], box: Box) -> tuple[float, float, float, float]:
    """One window's box moments M[q][p] -> centroid (frame px), roll, mass (Eq. 5, 6)."""
    area = m[0][0]
    if not area > 0:
        return math.nan, math.nan, math.nan, 0.0
    mx, my = m[0][1] / area, m[1][0] / area
    mu20, mu02 = m[0][2] / area - mx * mx, m[2][0] / area - my * my
    mu11 = m[1][1] / area - mx * my
    r = 0.5 * math.atan2(2 * mu11, mu20 - mu02) + math.pi / 2  # θ = r − π/2, leaning right by r
    return mx + box[0], my + box[1], r - math.pi if r > math.pi / 2 else r, area
