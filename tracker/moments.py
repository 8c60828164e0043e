"""Image moments as two matrix products, and the centroid and orientation they give.

For a mask m(y, x) the raw moments are M_pq = Σ x^p y^q m. With the power tables
X = [1, x, x²] (W, 3) and Y = [1, y, y²] (H, 3):

    R = m · X         (B, H, 3)  per-row sums Σ_x x^p m  ("row table")
    M = Yᵀ · R        (B, 3, 3)  M[p, q] = M_pq

so all six moments the paper uses (M00, M10, M01, M11, M20, M02) come from one pass over the
pixels. The row table is kept: the head's moments are sums over a band of its rows, with no
second pass (see tracker.head). Centroid (paper Eq. 5): x̄ = M10/M00, ȳ = M01/M00.
Orientation (Eq. 6, with atan2 so the quadrant is right): θ = ½·atan2(2μ11, μ20 − μ02),
the angle of the major axis from +x towards +y (image y points down, so θ > 0 is clockwise).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch


def power_table(n: int, dtype: torch.dtype = torch.float32) -> torch.Tensor:
    """(n, 3): columns 1, c, c² for c = 0..n-1."""
    c = torch.arange(n, dtype=torch.float64)
    return torch.stack([torch.ones_like(c), c, c * c], dim=1).to(dtype)


def row_table(mask: torch.Tensor, x_powers: torch.Tensor) -> torch.Tensor:
    """(B, H, W) float mask -> (B, H, 3) float64 per-row sums of 1, x, x²."""
    n, h, w = mask.shape
    # as (3, W) · (W, B·H): a GEMM with 3 output rows runs faster than one with 3 columns
    rows = torch.mm(x_powers.T.contiguous(), mask.reshape(n * h, w).T)
    return rows.T.to(torch.float64).view(n, h, 3)


def moments_from_rows(rows: torch.Tensor, y_powers: torch.Tensor,
                      weight: torch.Tensor | None = None) -> torch.Tensor:
    """(B, H, 3) row table, optionally times a (B, H) row weight -> (B, 3, 3) moments M[p, q]."""
    if weight is not None:
        rows = rows * weight.unsqueeze(-1)
    return torch.einsum("bhp,hq->bpq", rows, y_powers.to(torch.float64))


@dataclass
class Shape:
    """Per-frame centroid, central second moments and orientation (all (B,) float64)."""

    area: torch.Tensor
    cx: torch.Tensor
    cy: torch.Tensor
    mu20: torch.Tensor  # central moments divided by the area
    mu02: torch.Tensor
    mu11: torch.Tensor
    theta: torch.Tensor  # radians, major axis from +x towards +y (clockwise on screen)

    @property
    def roll(self) -> torch.Tensor:
        """Clockwise tilt of an upright shape's long axis from the vertical, radians in (-π/2, π/2].

        An upright axis has θ = ±π/2; a shape whose top leans right by r has θ = r − π/2.
        """
        r = self.theta + torch.pi / 2
        return torch.where(r > torch.pi / 2, r - torch.pi, r)


def shape_from_moments(m: torch.Tensor) -> Shape:
    """(B, 3, 3) raw moments -> Shape. Frames with zero area give NaN centroids."""
    area = m[:, 0, 0]
    safe = area.clamp_min(1e-12)
    cx, cy = m[:, 1, 0] / safe, m[:, 0, 1] / safe
    mu20 = m[:, 2, 0] / safe - cx * cx
    mu02 = m[:, 0, 2] / safe - cy * cy
    mu11 = m[:, 1, 1] / safe - cx * cy
    theta = 0.5 * torch.atan2(2 * mu11, mu20 - mu02)
    nan = torch.full_like(area, float("nan"))
    empty = area <= 0
    return Shape(area, torch.where(empty, nan, cx), torch.where(empty, nan, cy),
                 mu20, mu02, mu11, torch.where(empty, nan, theta))
