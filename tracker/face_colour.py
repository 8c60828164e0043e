"""The face's colour model: a YCrCb ratio histogram, back-projected into a face probability map.

Chroma (Cr, Cb of ITU-R BT.601 YCrCb) separates skin from most backgrounds and barely moves
with brightness; a few coarse brightness (Y) levels on top keep dark hair and a dark shirt of
skin-like chroma apart from the face. Each pixel falls in one of Y_BINS x BINS x BINS bins. The
model learnt from a detected face box is the ratio histogram of Swain and Ballard: for bin c,

    P(face | c) = H_face(c) / H_frame(c)

the share of the frame's pixels of that colour that lie on the face. It is the posterior of
"face" given the colour in the frame it was learnt from, so colours of the face that are also
common in the background (a beige wall) get a low weight by themselves. Both histograms are
smoothed by a small Gaussian in chroma (chroma noise moves a pixel by a bin), the ratio is scaled so
its top is 1/GAIN and clipped at 1: the whole face, shaded side included, comes out near 1.
Per frame the map is one table lookup: the model is expanded once into a table over 15-bit
colours (5 bits of B, G and R: the bin of each cell's centre), so a pixel costs a shift of
its bytes, a three-term dot product and a gather, batched in torch; no colour conversion per
frame.
"""

from __future__ import annotations

import torch

BINS = 32  # chroma bins per axis (8 levels each)
Y_BINS = 8  # brightness bins (32 levels each): 1 is chroma only (capture4 roll 2.8° -> 2.0°)
SMOOTH = 0.7  # Gaussian sigma of the histogram smoothing, in bins
GAIN = 4.0  # the ratio's top maps to 1/GAIN of the clip level
INNER = (1 / 6, 1 / 8)  # margins of the detector box left out of the face sample (x, y)

# BT.601 full-range Y, Cr, Cb from BGR, as rows of (B, G, R) weights
_Y = (0.114, 0.587, 0.299)
_CR = (-0.081312, -0.418688, 0.5)
_CB = (0.5, -0.331264, -0.168736)


def colour_bins(images: torch.Tensor) -> torch.Tensor:
    """(..., 3) uint8 BGR -> (...) int64 bin (Y_bin * BINS + Cr_bin) * BINS + Cb_bin."""
    weights = torch.tensor([_Y, _CR, _CB], dtype=torch.float32).T  # (3, 3)
    ycc = images.to(torch.float32) @ weights + torch.tensor([0.0, 128.0, 128.0])
    y = (ycc[..., 0] * (Y_BINS / 256.0)).clamp_(0, Y_BINS - 1).to(torch.int64)
    q = (ycc[..., 1:] * (BINS / 256.0)).clamp_(0, BINS - 1).to(torch.int64)
    return (y * BINS + q[..., 0]) * BINS + q[..., 1]


_CELL = torch.tensor([1024.0, 32.0, 1.0])  # the 15-bit cell's weights of B5, G5, R5


def colour_index(images: torch.Tensor, chunk: int = 4) -> torch.Tensor:
    """(B, H, W, 3) uint8 BGR -> (B, H, W) int32 15-bit colour (B5 G5 R5) = 1024 B5 + 32 G5
    + R5, as one small matrix product per pixel (exact in float32: at most 32767; at 320x240,
    one thread, 0.3 ms a frame against 0.5 for integer multiply-adds on the channels).
    `chunk` frames at a time: the temporaries of a whole batch fall out of the cache."""
    out = torch.empty(images.shape[:-1], dtype=torch.int32)
    for i in range(0, len(images), chunk):
        q = (images[i : i + chunk] >> 3).to(torch.float32)
        out[i : i + chunk] = q @ _CELL
    return out


def _cell_bins() -> torch.Tensor:
    """(32768,) int64: the colour bin of each 15-bit colour cell's centre."""
    levels = torch.arange(32, dtype=torch.uint8) * 8 + 4
    b, g, r = torch.meshgrid(levels, levels, levels, indexing="ij")
    return colour_bins(torch.stack([b, g, r], dim=-1).reshape(-1, 3))


def _smooth(hist: torch.Tensor) -> torch.Tensor:
    """(Y_BINS*BINS*BINS,) counts -> the same, each Y level smoothed in chroma by a separable
    Gaussian."""
    r = torch.arange(-2, 3, dtype=torch.float64)
    k = torch.exp(-0.5 * (r / SMOOTH) ** 2)
    k = (k / k.sum()).to(hist.dtype)
    h = hist.view(Y_BINS, 1, BINS, BINS)
    h = torch.nn.functional.conv2d(h, k.view(1, 1, 5, 1), padding=(2, 0))
    h = torch.nn.functional.conv2d(h, k.view(1, 1, 1, 5), padding=(0, 2))
    return h.view(-1)


class ColourModel:
    """P(face | colour) as lookup tables, learnt from one frame and a face box."""

    _cells: torch.Tensor | None = None  # the 15-bit cells' chroma bins, made once

    def __init__(self, table: torch.Tensor) -> None:
        self.table = table  # (Y_BINS*BINS*BINS,) float32 in [0, 1], by colour bin
        if ColourModel._cells is None:
            ColourModel._cells = _cell_bins()
        self.lookup = table[ColourModel._cells]  # (32768,) by 15-bit colour

    @classmethod
    def learn(cls, image: torch.Tensor, box: tuple[int, int, int, int]) -> ColourModel:
        """From one (H, W, 3) uint8 BGR frame and the face box (x0, y0, x1, y1) in pixels."""
        bins = colour_bins(image)
        x0, y0, x1, y1 = box
        dx, dy = round((x1 - x0) * INNER[0]), round((y1 - y0) * INNER[1])
        face = bins[y0 + dy : y1 - dy, x0 + dx : x1 - dx].reshape(-1)
        n = Y_BINS * BINS * BINS
        h_face = _smooth(torch.bincount(face, minlength=n).to(torch.float32))
        h_all = _smooth(torch.bincount(bins.reshape(-1), minlength=n).to(torch.float32))
        ratio = h_face / h_all.clamp_min(1e-6)
        top = ratio.max().clamp_min(1e-6)
        return cls((ratio * (GAIN / top)).clamp_(max=1.0))

    def probability(self, colours: torch.Tensor) -> torch.Tensor:
        """(B, H, W) 15-bit colours (`colour_index`) -> (B, H, W) float32 face probability
        (index_select: a third of the time of indexing with the tensor)."""
        return self.lookup.index_select(0, colours.view(-1)).view(colours.shape)
