"""The head inside the person's silhouette: neck, head centroid, roll and the turn ratio.

Roll is measured on the head alone (the whole silhouette's axis follows shoulders and arms).

**Head band.** The head is the band of rows from the top of the silhouette down to the neck,
found from the width profile n(y) (mask pixels per row, smoothed over 3 rows), batched:
top = the first row at least 2 px wide; (a) the chin is passed at the first row narrower
than SHRINK x the widest row above it (that width is the head's, w); the shoulders start at
the first row below wider than SHOULDER·w; the neck is the narrowest row between. (b) When
the head leans into the shoulders with no chin narrowing first, w is the widest row down to
the depth at which the band is HEAD_ASPECT x as tall as it is wide, the shoulders start at
the first row wider than SHOULDER·w, and the neck is the narrowest row between the head's
widest row and them. The neck is the higher of the two. Where no shoulders show (a head
alone in the frame, hair down to the shoulders) the head is the top HEAD_FALLBACK of the
silhouette's height.

**Roll.** A silhouette head is nearly round, so the paper's Eq. 6 orientation of the head band
is ill-conditioned: the neck's stub alone sets the axis (20° mean error on the composite, see
docs/tracker.md). The head's axis is instead the line from the neck point (the neck row's
centre) to the head band's centroid. A horizontal band of a tilted head is itself biased
(about half the true angle), so the measurement is rotation-normalised: rotate the mask
upright by the current estimate about the head centroid, measure the residual axis
angle there, add it, and repeat (`ITERATIONS`). The mask is not resampled: its pixels are
kept as weighted points, and each rotation only re-bins them into rotated rows. The fixed
point is the angle at which the upright head is left/right balanced about its neck, where
the band is unbiased. A frame whose residual jumps (more than DIVERGE and twice the last)
stops iterating: the rotated band has latched onto an arm or a reflection. The upright passes
see only the mask within HEAD_WINDOW head heights of the first pass's head centroid (the first
pass, upright, finds the head reliably): a rotated band can then no longer reach a region that
joins the silhouette far from the head, such as John's reflection on the Wallflower table.

**Turn cue** (the paper's "tilt", Eq. 7): in the upright frame, the head's widths left and
right of its centroid, summed over the band's rows. Each row is taken as one run of pixels,
so its ends follow from its count n and mean x̄ (x̄ ∓ (n−1)/2) in the row table.

Heads are measured on the person mask reduced to at most 160 px wide (area averaging, a soft
mask), so the cost does not grow with the analysis size; positions are scaled back.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import torch
import torch.nn.functional as F

from snhc.tracker.moments import moments_from_rows, power_table

SHRINK = 0.85  # below the chin: a row this much narrower than the widest above it
SHOULDER = 1.3  # shoulders: a row this much wider than the head
HEAD_ASPECT = 0.8  # a head is at least this tall for its width
MIN_HEAD_ROWS = 4
HEAD_FALLBACK = 0.3
MIN_ROW = 2.0  # px: a row narrower than this is not part of the silhouette
ITERATIONS = 3
DIVERGE = math.radians(8.0)  # a residual above this and twice the last stops a frame
HEAD_WIDTH = 160  # px: the head is measured at most this wide
MAX_ROLL = math.radians(60.0)  # a neck rolls less: larger estimates are kept from running off
HEAD_WINDOW = 3.0  # the upright passes see only points this many head heights from the head


@dataclass
class Head:
    cx: torch.Tensor  # (B,) float64 head centroid, analysis pixels
    cy: torch.Tensor
    neck_x: torch.Tensor  # (B,) neck point, analysis pixels
    neck_y: torch.Tensor
    roll: torch.Tensor  # (B,) radians, clockwise on screen
    ratio: torch.Tensor  # (B,) left width / right width about the centroid (upright frame)
    height: torch.Tensor  # (B,) head band height, analysis pixels
    fallback: torch.Tensor  # (B,) bool: no neck narrowing was found


def _first(cond: torch.Tensor, y: torch.Tensor, end: torch.Tensor) -> torch.Tensor:
    """Index of the first True along dim 1, or `end` (the length) when there is none."""
    return torch.where(cond, y, end).amin(dim=1, keepdim=True)


# tensor constants: a Python scalar in torch.where costs a tensor made and converted per call
_INF = torch.tensor(math.inf, dtype=torch.float64)
_NINF = torch.tensor(-math.inf, dtype=torch.float64)


@functools.cache
def _row_tables(h: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(1, h) row indices, the (1, h) neighbour counts of `_smooth3` (2 at the ends, else 3)
    and h as a tensor, made once per length: a head pass runs many times per frame."""
    count = torch.full((1, h), 3.0, dtype=torch.float64)
    count[:, [0, -1]] = 2.0
    return torch.arange(h).view(1, h), count, torch.tensor(h)


def _smooth3(x: torch.Tensor) -> torch.Tensor:
    """Mean over 3 neighbouring rows (2 at the ends), along dim 1."""
    total = x.clone()
    total[:, 1:] += x[:, :-1]
    total[:, :-1] += x[:, 1:]
    return total / _row_tables(x.shape[1])[1]


def find_neck(widths: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(B, H) row widths -> (top, neck, fallback) per frame; the band is top <= y < neck."""
    h = widths.shape[1]
    smooth = _smooth3(widths.double())
    y, _, end = _row_tables(h)
    inside = smooth >= MIN_ROW
    top = _first(inside, y, end)
    bottom = h - 1 - _first(inside.flip(1), y, end)
    run_max = torch.cummax(smooth, dim=1).values
    # (a) below the chin: the first row narrower than SHRINK x the widest row above it
    chin = _first((smooth < SHRINK * run_max) & (y > top + 2) & (run_max >= 4), y, end)
    head_w = run_max.gather(1, chin.clamp(max=h - 1))
    shoulder = _first((y > chin) & (smooth > SHOULDER * head_w), y, end)
    neck = torch.where((y >= chin) & (y < shoulder), smooth, _INF).argmin(1, keepdim=True)
    neck = torch.where(shoulder >= h, end, neck)
    # (b) no chin before the shoulders (a head leaning into them): the shoulders start at the
    # first row wider than SHOULDER x the head, whose width is that of the widest row down to
    # where the band is HEAD_ASPECT x as tall as it is wide
    depth = y - top
    square = _first((depth > MIN_HEAD_ROWS) & (depth >= HEAD_ASPECT * run_max), y, end)
    head_w = run_max.gather(1, square.clamp(max=h - 1))
    shoulder = _first((y > square) & (smooth > SHOULDER * head_w), y, end)
    widest = torch.where((y >= top) & (y <= square), smooth, _NINF).argmax(1, keepdim=True)
    neck_b = torch.where((y >= widest) & (y < shoulder), smooth, _INF).argmin(1, keepdim=True)
    neck_b = torch.where((square >= h) | (shoulder >= h), end, neck_b)
    neck = torch.minimum(neck, neck_b)  # h where neither finds a neck
    fallback = neck >= h
    guess = top + (HEAD_FALLBACK * (bottom - top + 1).clamp_min(1)).round().long()
    neck = torch.where(fallback, guess, neck)
    neck = torch.maximum(neck.clamp(max=h - 1), top + 1).clamp(max=h - 1)
    return top.squeeze(1), neck.squeeze(1), fallback.squeeze(1)


@dataclass
class _Axis:
    cx: torch.Tensor
    cy: torch.Tensor
    nx: torch.Tensor
    ny: torch.Tensor
    angle: torch.Tensor  # clockwise tilt of neck -> head centroid from the vertical
    ratio: torch.Tensor
    height: torch.Tensor
    fallback: torch.Tensor


class _Points:
    """The reduced person masks, binned into rows of the upright or of any rotated frame.

    Upright, the row table is one matrix product of the mask. For the rotated passes the mask's
    pixels near the head (`keep_near`) become weighted points, padded per frame to (B, P)
    coordinate arrays (weight 0 in the padding), so each rotation is a few batched element-wise
    operations and three index-adds.
    """

    def __init__(self, mask: torch.Tensor, origin: tuple[int, int] = (0, 0)) -> None:
        """`mask` may be a crop whose top-left pixel is at `origin` (x, y) in the frame: points
        and rows are in frame coordinates either way, so a crop gives the same results."""
        self.mask = mask
        self.frames, h, w = mask.shape
        self.xs = torch.arange(w, dtype=torch.float32) + origin[0]  # frame coordinates
        self.ys = torch.arange(h, dtype=torch.float32) + origin[1]
        # rows oy-r .. oy+h+r-1 (r = the crop's diagonal) hold any rotation of the crop about a
        # point in it, so no point is clamped into an end row (where it could fake a head top)
        self.reach = math.ceil(math.hypot(h, w))
        self.offset = self.reach - origin[1]  # row index of frame row y: y + offset
        self.bins = h + 2 * self.reach
        self.base = (torch.arange(self.frames) * self.bins).view(-1, 1)
        self.row_index = torch.arange(self.bins).view(1, -1)
        self.y_powers = power_table(self.bins, torch.float64)
        self.y_powers[:, 1] -= self.offset
        self.y_powers[:, 2] = self.y_powers[:, 1] ** 2

    def upright(self, ratio: bool = True) -> _Axis:
        """The first pass: the mask's own rows (exact sums in float64)."""
        x = self.xs.double()
        rows = torch.matmul(self.mask.double(), torch.stack((torch.ones_like(x), x, x * x), 1))
        return self.measure(F.pad(rows, (0, 0, self.reach, self.reach)), ratio)

    def keep_near(self, cx: torch.Tensor, cy: torch.Tensor, radius: torch.Tensor) -> None:
        """The mask's pixels within `radius` of (cx, cy), per frame, become the points."""
        dx = self.xs.view(1, 1, -1) - cx.float().view(-1, 1, 1)
        dy = self.ys.view(1, -1, 1) - cy.float().view(-1, 1, 1)
        near = (dx * dx + dy * dy <= radius.float().view(-1, 1, 1) ** 2) & (self.mask > 0)
        b, i, j = near.nonzero(as_tuple=True)
        counts = torch.bincount(b, minlength=self.frames)
        pos = torch.arange(len(b)) - (torch.cumsum(counts, 0) - counts)[b]
        size = max(1, int(counts.max())) if len(b) else 1
        self.x, self.y, self.w = (torch.zeros(self.frames, size) for _ in range(3))
        self.x[b, pos], self.y[b, pos], self.w[b, pos] = self.xs[j], self.ys[i], self.mask[b, i, j]

    def rows(self, angle: torch.Tensor, cx: torch.Tensor, cy: torch.Tensor) -> torch.Tensor:
        """(B, bins, 3) row table of the masks turned counter-clockwise by `angle` about c."""
        c, s = torch.cos(angle).float().view(-1, 1), torch.sin(angle).float().view(-1, 1)
        cx, cy = cx.float().view(-1, 1), cy.float().view(-1, 1)
        # screen counter-clockwise rotation about c (image y points down)
        u = torch.addcmul(torch.addcmul(cx - c * cx - s * cy, self.x, c), self.y, s)
        v = torch.addcmul(torch.addcmul(cy + s * cx - c * cy, self.x, -s), self.y, c)
        row = v.round_().long().add_(self.offset).clamp_(0, self.bins - 1).add_(self.base).view(-1)
        wu = self.w * u
        table = torch.zeros(3, self.frames * self.bins)  # three index-adds beat one of (N, 3)
        for k, weight in enumerate((self.w, wu, wu * u)):
            table[k].index_add_(0, row, weight.view(-1))
        return table.T.double().view(self.frames, self.bins, 3)

    def axis(self, angle: torch.Tensor, cx: torch.Tensor, cy: torch.Tensor,
             ratio: bool = True) -> _Axis:
        """Head band, neck point, axis angle and width ratio in the rotated frame."""
        return self.measure(self.rows(angle, cx, cy), ratio)

    def measure(self, rows: torch.Tensor, ratio: bool = True) -> _Axis:
        """Head band, neck point, axis angle and (with `ratio`; else NaN) width ratio from a
        (B, bins, 3) row table."""
        n = rows.shape[0]
        count = rows[:, :, 0]
        top, neck, fallback = find_neck(count)
        y = self.row_index
        band = ((y >= top.unsqueeze(1)) & (y < neck.unsqueeze(1))).double()
        m = moments_from_rows(rows, self.y_powers, band)
        area = m[:, 0, 0].clamp_min(1e-9)
        hx, hy = m[:, 1, 0] / area, m[:, 0, 1] / area
        at_neck = rows.gather(1, neck.view(n, 1, 1).expand(n, 1, 3)).squeeze(1)
        nx = torch.where(at_neck[:, 0] > 0, at_neck[:, 1] / at_neck[:, 0].clamp_min(1e-9), hx)
        ny = (neck - self.offset).double()
        tilt = torch.atan2(hx - nx, (ny - hy).clamp_min(1e-6))
        height = (neck - top).double()
        if not ratio:  # only the last pass's ratio is used: the others skip its dozen ops
            return _Axis(hx, hy, nx, ny, tilt, torch.full_like(hx, math.nan), height, fallback)
        mean_x = rows[:, :, 1] / count.clamp_min(1e-9)
        half = (count - 1).clamp_min(0) / 2
        used = band * (count >= MIN_ROW)
        left = ((hx.unsqueeze(1) - (mean_x - half)).clamp_min(0) * used).sum(1)
        right = (((mean_x + half) - hx.unsqueeze(1)).clamp_min(0) * used).sum(1)
        return _Axis(hx, hy, nx, ny, tilt, left / right.clamp_min(1e-9), height, fallback)


def measure_head(person: torch.Tensor, iterations: int = ITERATIONS, *,
                 origin: tuple[int, int] = (0, 0), shape: tuple[int, int] | None = None) -> Head:
    """Head centroid, neck, roll and turn ratio of (B, H, W) person masks (float or bool).

    `person` may be a crop (tracker.regions) of frames of `shape` (H, W), its top-left pixel
    at `origin` (x, y): the result is the same as for the whole frames, in frame pixels.
    """
    n, h, w = person.shape
    x0, y0 = origin
    f = max(1, math.ceil((shape or (h, w))[1] / HEAD_WIDTH))
    if x0 % f or y0 % f:  # reduce on the frame's grid of f x f blocks
        person = F.pad(person.to(torch.uint8) if person.dtype == torch.bool else person,
                       (x0 % f, 0, y0 % f, 0))
        x0, y0 = x0 - x0 % f, y0 - y0 % f
    mask = _reduce(person, f) if f > 1 else person.float()
    points = _Points(mask, (x0 // f, y0 // f))
    first = points.upright(ratio=iterations == 0)
    roll, cx, cy = first.angle.clamp(-MAX_ROLL, MAX_ROLL), first.cx, first.cy
    points.keep_near(cx, cy, HEAD_WINDOW * first.height)
    # Each pass measures the residual tilt in the frame made upright by the estimate so far.
    # The first pass underestimates by about half, so a sound residual is at most about the
    # last one; a frame whose residual jumps (the rotated band latched onto an arm or a
    # reflection) keeps its last estimate instead of running away.
    active = torch.ones_like(first.fallback)
    previous = first.angle.abs()
    last, measured_at = first, torch.zeros_like(roll)
    for k in range(iterations):
        # positions and ratio come from the last pass, nearly upright, mapped back by its angle
        last, measured_at = points.axis(roll, cx, cy, ratio=k == iterations - 1), roll
        residual = last.angle
        active &= ~(residual.abs() > (2 * previous).clamp_min(DIVERGE))
        roll = torch.where(active, (roll + residual).clamp(-MAX_ROLL, MAX_ROLL), roll)
        previous = torch.where(active, residual.abs(), previous)
    nx, ny = _unrotate(last.nx, last.ny, measured_at, cx, cy)
    hx, hy = _unrotate(last.cx, last.cy, measured_at, cx, cy)
    scale = float(f)

    def to_analysis(v: torch.Tensor) -> torch.Tensor:
        return (v + 0.5) * scale - 0.5  # pixel centres of the reduced grid

    return Head(to_analysis(hx), to_analysis(hy), to_analysis(nx), to_analysis(ny),
                roll, last.ratio, last.height * scale, first.fallback)


def _reduce(mask: torch.Tensor, f: int) -> torch.Tensor:
    """(B, H, W) -> (B, ceil(H/f), ceil(W/f)) float mean over f×f blocks (a soft mask).

    A bool mask is summed as bytes (a quarter of a float mask's memory traffic) while the
    block sums fit in them; the means are the same either way.
    """
    n, h, w = mask.shape
    hb, wb = -(-h // f), -(-w // f)
    small = mask.dtype == torch.bool and f * f <= 255
    if small:
        mask = mask.view(torch.uint8)
    if (hb * f, wb * f) != (h, w):
        mask = F.pad(mask, (0, wb * f - w, 0, hb * f - h))
    dtype = torch.uint8 if small else None
    cols = mask.reshape(n, hb * f, wb, f).sum(dim=3, dtype=dtype)
    return cols.view(n, hb, f, wb).sum(dim=2, dtype=dtype).float() / (f * f)


def _unrotate(x: torch.Tensor, y: torch.Tensor, angle: torch.Tensor, cx: torch.Tensor,
              cy: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Map a point of a frame rotated counter-clockwise by `angle` about (cx, cy) back."""
    dx, dy = x - cx, y - cy
    c, s = torch.cos(angle), torch.sin(angle)
    return cx + c * dx - s * dy, cy + s * dx + c * dy
