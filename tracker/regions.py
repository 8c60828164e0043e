"""Noise removal and the person's region: the paper's "contours with an area threshold", tensorised.

The paper finds contours in the foreground mask and keeps the region whose area passes a
threshold, so reflections, shadows and sensor noise (small blobs) drop out. Tracing contours
is sequential, so this does the equivalent on a coarse block grid:

1. The mask is cut into b×b blocks (b = width // 40: 4 px at 160x120, 16 px at 640x480) and a
   block is "on" when at least a quarter of its pixels are foreground. Isolated noise pixels
   never fill a block; this replaces a morphological opening.
2. Connected components of the on-blocks (8-connected) by label propagation: every block takes
   the largest label among its neighbours (a 3x3 max-pool) until nothing changes. The grid is
   about 40x30, so this converges in a few dozen cheap steps, for a whole batch at once.
3. Each component's area is the number of foreground *pixels* in its blocks; the person is the
   largest component, provided it reaches `min_area` (a fraction of the frame). Otherwise the
   frame has no person.
4. The person's mask is the fine mask inside the chosen blocks grown by one block, so the
   silhouette keeps its exact pixel boundary.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F

DEFAULT_MIN_AREA = 0.02  # fraction of the frame: the paper's area threshold
BLOCK_FILL = 0.25  # fraction of a block's pixels that must be foreground


@dataclass
class Regions:
    person: torch.Tensor  # (B, H, W) float32 0/1: the chosen region's pixels
    found: torch.Tensor  # (B,) bool: a region passed the area threshold
    area: torch.Tensor  # (B,) int64: foreground pixels in the chosen region's blocks
    count: torch.Tensor  # (B,) int64: number of components on the block grid


def block_size(width: int) -> int:
    return max(2, width // 40)


def block_counts(mask: torch.Tensor, b: int) -> torch.Tensor:
    """(B, H, W) bool -> (B, ceil(H/b), ceil(W/b)) foreground pixels per block."""
    n, h, w = mask.shape
    hb, wb = -(-h // b), -(-w // b)
    m = mask.to(torch.uint8)
    if (hb * b, wb * b) != (h, w):
        m = F.pad(m, (0, wb * b - w, 0, hb * b - h))
    return m.view(n, hb, b, wb, b).sum(dim=(2, 4), dtype=torch.int32)


def label_blocks(on: torch.Tensor, check_every: int = 8) -> torch.Tensor:
    """(B, Hb, Wb) bool -> float32 labels: 0 off, else the component's largest block index + 1."""
    n, hb, wb = on.shape
    onf = on.to(torch.float32).unsqueeze(1)
    ids = torch.arange(1, hb * wb + 1, dtype=torch.float32).view(1, 1, hb, wb)
    labels = ids * onf
    while True:
        before = labels
        for _ in range(check_every):
            labels = F.max_pool2d(labels, 3, stride=1, padding=1) * onf
        if torch.equal(labels, before):
            return labels.squeeze(1)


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
    chosen = (labels == best.view(n, 1, 1).float()) & found.view(n, 1, 1)
    grown = F.max_pool2d(chosen.float().unsqueeze(1), 3, stride=1, padding=1).squeeze(1)
    full = grown.repeat_interleave(b, 1).repeat_interleave(b, 2)[:, :h, :w]
    return Regions(full * mask, found, best_area, count)
