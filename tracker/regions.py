"""Noise removal and the person's region: the paper's "contours with an area threshold", tensorised.

The paper finds contours in the foreground mask and keeps the region whose area passes a
threshold, so reflections, shadows and sensor noise (small blobs) drop out. Tracing contours
is sequential, so this does the equivalent on a coarse block grid:

1. The mask is cut into b×b blocks (b = width // 40: 4 px at 160x120, 16 px at 640x480) and a
   block is "on" when at least a quarter of its pixels are foreground. Isolated noise pixels
   never fill a block; this replaces a morphological opening.
2. Connected components of the on-blocks (4-connected), for a whole batch at once: every run
   of on-blocks along a row takes its largest label, then every run along a column, and so
   on until nothing changes. A blob converges in a few rounds (one per turn of its outline),
   not in one step per block of its diameter as 3x3 max-pool propagation would.
3. Each component's area is the number of foreground *pixels* in its blocks; the person is the
   largest component, provided it reaches `min_area` (a fraction of the frame). Otherwise the
   frame has no person.
4. The person's mask is the fine mask inside the chosen blocks grown by one block, so the
   silhouette keeps its exact pixel boundary. It is kept cropped to the batch's box: the
   block-aligned bounding box of the grown blocks of every frame. The later stages (moments,
   head) work on that crop only, so their cost follows the person's size, not the frame's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
import torch.nn.functional as F

DEFAULT_MIN_AREA = 0.02  # fraction of the frame: the paper's area threshold
BLOCK_FILL = 0.25  # fraction of a block's pixels that must be foreground


@dataclass
class Regions:
    crop: torch.Tensor  # (B, y1 - y0, x1 - x0) bool: the chosen region's pixels inside `box`
    box: tuple[int, int, int, int]  # (y0, y1, x0, x1) pixels, block-aligned, same for the batch
    shape: tuple[int, int]  # (H, W) of the frames
    found: torch.Tensor  # (B,) bool: a region passed the area threshold
    area: torch.Tensor  # (B,) int64: foreground pixels in the chosen region's blocks
    count: torch.Tensor  # (B,) int64: number of components on the block grid
    blocks: torch.Tensor  # (B, Hb, Wb) bool: the chosen region's blocks grown by one block

    @property
    def person(self) -> torch.Tensor:
        """(B, H, W) bool: the chosen region's pixels in the whole frame."""
        y0, y1, x0, x1 = self.box
        full = torch.zeros(len(self.crop), *self.shape, dtype=torch.bool)
        full[:, y0:y1, x0:x1] = self.crop
        return full

    def covers(self, k: int, x: float, y: float) -> bool:
        """Whether frame k's chosen region (its grown blocks) covers the pixel (x, y)."""
        b = block_size(self.shape[1])
        i, j = math.floor(y) // b, math.floor(x) // b
        inside = 0 <= i < self.blocks.shape[1] and 0 <= j < self.blocks.shape[2]
        return inside and bool(self.blocks[k, i, j])

    @property
    def covered(self) -> torch.Tensor:
        """(B, H, W) bool: every pixel of the chosen region's grown blocks, foreground or not
        (where the person is, including parts that look like the background)."""
        return _pixels(self.blocks, self.shape)

    @property
    def covered_any(self) -> torch.Tensor:
        """(H, W) bool: `covered` in any frame of the batch."""
        return _pixels(self.blocks.any(0, keepdim=True), self.shape)[0]


def _pixels(blocks: torch.Tensor, shape: tuple[int, int]) -> torch.Tensor:
    """(B, Hb, Wb) block grid -> (B, H, W) pixels."""
    h, w = shape
    b = block_size(w)
    return blocks.repeat_interleave(b, 1).repeat_interleave(b, 2)[:, :h, :w]


def block_size(width: int) -> int:
    return max(2, width // 40)


def block_counts(mask: torch.Tensor, b: int) -> torch.Tensor:
    """(B, H, W) bool -> (B, ceil(H/b), ceil(W/b)) foreground pixels per block."""
    n, h, w = mask.shape
    hb, wb = -(-h // b), -(-w // b)
    m = mask.view(torch.uint8)  # no copy
    if (hb * b, wb * b) != (h, w):
        m = F.pad(m, (0, wb * b - w, 0, hb * b - h))
    # two contiguous reductions are much faster than one over dims (2, 4); the first stays in
    # uint8 (b <= 255 pixels per block row), so the full-size mask is never widened to int32
    if b <= 255:
        cols = m.view(n, hb * b, wb, b).sum(dim=3, dtype=torch.uint8).to(torch.int32)
    else:
        cols = m.view(n, hb * b, wb, b).sum(dim=3, dtype=torch.int32)
    return cols.view(n, hb, b, wb).sum(dim=2)


class _Runs:
    """The runs of on-cells along one dim of a bool grid, prepared for run maxima.

    Cells of run k are lifted by k·big (big > any label), so a running maximum (cummax) can
    never leak from an earlier run into a later one; the backward pass lowers them by k·big
    instead. Forward and backward prefix maxima together give each cell its run's maximum.
    The run structure never changes while labels propagate, so it is computed once.
    """

    def __init__(self, on: torch.Tensor, dim: int) -> None:
        self.dim = dim
        big = float(on.numel() + 1)
        starts = on & ~F.pad(on.narrow(dim, 0, on.shape[dim] - 1), _pad_before(dim, on.dim()))
        self.lift = torch.cumsum(starts, dim=dim).to(torch.float64) * big
        self.onf = on.to(torch.float64)
        self.up = self.lift * self.onf  # forward input offsets (0 off the runs)
        self.down = torch.where(on, -self.lift, -math.inf)  # backward input offsets

    def max(self, labels: torch.Tensor) -> torch.Tensor:
        """Every cell of a run gets the run's largest label (off cells stay 0)."""
        d = self.dim
        fwd = torch.cummax(labels + self.up, dim=d).values - self.lift
        bwd = torch.cummax((labels + self.down).flip(d), dim=d).values.flip(d) + self.lift
        return torch.maximum(fwd, bwd) * self.onf


def _pad_before(dim: int, ndim: int) -> tuple[int, ...]:
    """F.pad widths that add one zero before index 0 of `dim`."""
    pad = [0] * (2 * ndim)
    pad[2 * (ndim - 1 - dim)] = 1
    return tuple(pad)


def label_blocks(on: torch.Tensor) -> torch.Tensor:
    """(B, Hb, Wb) bool -> float64 labels (4-connected): 0 off, else the component's largest
    block index + 1. Alternating row and column run maxima converge in a few rounds."""
    n, hb, wb = on.shape
    rows, cols = _Runs(on, 2), _Runs(on, 1)
    labels = torch.arange(1, hb * wb + 1, dtype=torch.float64).view(1, hb, wb) * rows.onf
    while True:
        before = labels
        labels = cols.max(rows.max(labels))
        if torch.equal(labels, before):
            return labels


def person_region(mask: torch.Tensor, min_area: float = DEFAULT_MIN_AREA) -> Regions:
    """Pick the largest foreground region per frame from (B, H, W) bool masks."""
    n, h, w = mask.shape
    b = block_size(w)
    counts = block_counts(mask, b)
    on = counts >= max(1, round(BLOCK_FILL * b * b))
    labels = label_blocks(on)
    flat = labels.view(n, -1).long()
    cells = flat.shape[1]
    areas = torch.zeros(n, cells + 1, dtype=torch.int64)
    areas.scatter_add_(1, flat, counts.view(n, -1).long())
    areas[:, 0] = 0
    best_area, best = areas.max(dim=1)
    found = best_area >= min_area * h * w
    present = torch.zeros(n, cells + 1, dtype=torch.bool)
    present.scatter_(1, flat, True)
    count = present[:, 1:].sum(1)
    chosen = (labels == best.view(n, 1, 1).double()) & found.view(n, 1, 1)
    grown = _grow(_grow(chosen, 1), 2)
    r0, r1, c0, c1 = _box(grown)
    hb, wb = grown.shape[1:]
    if (hb * b, wb * b) != (h, w):
        mask = F.pad(mask, (0, wb * b - w, 0, hb * b - h))
    fine = mask[:, r0 * b : r1 * b, c0 * b : c1 * b].unflatten(1, (r1 - r0, b))
    # the block grid widened to pixel columns first: the AND's inner loop then runs along
    # whole rows, not along one block's b pixels
    cols = grown[:, r0:r1, c0:c1].repeat_interleave(b, dim=2)
    person = fine & cols.unsqueeze(2)
    box = (r0 * b, min(r1 * b, h), c0 * b, min(c1 * b, w))
    crop = person.reshape(n, (r1 - r0) * b, (c1 - c0) * b)[:, : box[1] - box[0], : box[3] - box[2]]
    return Regions(crop, box, (h, w), found, best_area, count, grown)


def _box(cells: torch.Tensor) -> tuple[int, int, int, int]:
    """Block rows r0:r1 and columns c0:c1 holding every on cell of the batch (one cell when
    there is none, so later stages keep their shapes)."""
    rows = cells.any(2).any(0).nonzero()
    cols = cells.any(1).any(0).nonzero()
    if not len(rows):
        return 0, 1, 0, 1
    return int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1


def _grow(cells: torch.Tensor, dim: int) -> torch.Tensor:
    """Dilate a bool grid by one cell along `dim` (two passes make a 3x3 dilation)."""
    k = cells.shape[dim]
    out = cells.clone()
    out.narrow(dim, 1, k - 1).logical_or_(cells.narrow(dim, 0, k - 1))
    out.narrow(dim, 0, k - 1).logical_or_(cells.narrow(dim, 1, k - 1))
    return out
