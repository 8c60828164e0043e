"""The reference background model (paper Eq. 1-3) and the per-pixel foreground test.

During the reference phase the model keeps, per pixel and channel, the running sums
S = Σx and Sq = Σx² (exact int32: up to MAX_FRAMES frames of 255²), never a stack of frames.
Then mean μ = S/N and σ = sqrt(Sq/N − μ²) (the paper's Eq. 2 drops the 1/N inside the root).

A pixel is foreground when any channel deviates from μ by more than α·max(σ, σ_floor)
(Eq. 3, plus a floor so perfectly still pixels do not flicker on one grey level of noise).
Inputs are integers, so the test is folded into two uint8 thresholds per channel:
x > μ + ασ  ⇔  x > floor(μ + ασ)  and  x < μ − ασ  ⇔  x < ceil(μ − ασ).
With lo <= hi, "lo <= x <= hi" is one comparison in wrapping uint8 arithmetic:
(x − lo) mod 256 <= hi − lo. The per-frame test is a subtraction and a comparison per
channel, with no float arithmetic at all.

Long sessions: after the reference phase the mean adapts slowly where there is no person (a
selective running average over chunks of frames, `accumulate` then `adapt`), and follows a
change of the light everywhere, so a slow change of the light does not flood the mask.
σ stays the reference's: it is the sensor noise, which the light barely changes. The tracker
refreshes the bounds from the adapted mean after each chunk.
"""

from __future__ import annotations

import torch

DEFAULT_ALPHA = 4.0
DEFAULT_SIGMA_FLOOR = 2.0  # grey levels
DEFAULT_ADAPT = 0.01  # per frame: the mean follows a change of the light in about 100 frames
MAX_FRAMES = (2**31 - 1) // 255**2  # 33025 reference frames keep Sq exact in int32
CHUNK = 2**18  # values per step of the bounds' float64 arithmetic (bounded memory at 4096²)
LIGHT_SAMPLE = 7  # the light's change is the median of every 7th free pixel (cheaper, as good)
ADAPT_SAMPLE = 4  # every 4th frame goes into the selective average


class BackgroundModel:
    """Running per-pixel statistics of the empty scene; `thresholds` gives the Eq. 3 bounds."""

    def __init__(self, height: int, width: int, channels: int = 3) -> None:
        self.shape = (height, width, channels)
        self.reset()

    def reset(self) -> None:
        """Forget everything: the next frames added are a new reference phase."""
        self.n = 0
        self.s = torch.zeros(self.shape, dtype=torch.int32)
        self.sq = torch.zeros(self.shape, dtype=torch.int32)
        self._mean: torch.Tensor | None = None  # float64, adapted after the reference phase
        self._chunk: torch.Tensor | None = None  # int32 sum of the frames since the last adapt
        self._band: tuple[tuple[float, float], torch.Tensor] | None = None  # cached, float32

    def add(self, frames: torch.Tensor) -> None:
        """Accumulate (H, W, C) or (B, H, W, C) uint8 frames."""
        frames = frames.reshape(-1, *self.shape)
        if self.n + len(frames) > MAX_FRAMES:
            raise ValueError(f"at most {MAX_FRAMES} reference frames")
        for frame in frames:  # one frame at a time: in place, no temporaries of the batch
            x = frame.to(torch.int32)
            self.s.add_(x)
            self.sq.addcmul_(x, x)
        self.n += len(frames)

    @property
    def mean(self) -> torch.Tensor:
        if self._mean is not None:
            return self._mean
        return self.s.double() / max(self.n, 1)

    @property
    def reference_mean(self) -> torch.Tensor:
        return self.s.double() / max(self.n, 1)

    @property
    def std(self) -> torch.Tensor:
        mean = self.reference_mean
        return (self.sq.double() / max(self.n, 1) - mean * mean).clamp_min(0).sqrt()

    def accumulate(self, frames: torch.Tensor, keep: torch.Tensor, first: int = 0) -> None:
        """Add (B, H, W, C) uint8 frames, numbered from `first`, to the running chunk of the
        selective average (every ADAPT_SAMPLE-th: the light changes slowly); `keep` (H, W)
        bool is where the person was in any of them. Exact int32 sums of frames chosen by
        number: the result does not depend on how the chunk was batched."""
        if self._chunk is None:
            self._chunk = torch.zeros(self.shape, dtype=torch.int32)
            self._chunk_keep = torch.zeros(self.shape[:2], dtype=torch.bool)
            self._chunk_n = 0
        for k in range(-first % ADAPT_SAMPLE, len(frames), ADAPT_SAMPLE):
            self._chunk.add_(frames[k])  # in place: a sum over dim 0 with a cast is 30x slower
            self._chunk_n += 1
        self._chunk_keep.logical_or_(keep)

    def adapt(self, per_frame: float) -> None:
        """End of a chunk: move the mean towards the chunk's mean. First the whole mean by the
        median change where no person was (a change of the light reaches every pixel, also
        those behind the person, where a selective average alone would fall behind it and
        then take the flooded part for the person), then, where no person was, by the share
        of what remains that `per_frame` gives over the chunk's frames (the selective running
        average)."""
        if self._chunk is None or not self._chunk_n:
            return
        rate = 1 - (1 - per_frame) ** (self._chunk_n * ADAPT_SAMPLE)
        if self._mean is None:  # float32 from now on: exactness matters only for the reference
            self._mean = self.s.float().div_(max(self.n, 1))
        change = self._chunk.float().div_(self._chunk_n).sub_(self._mean)
        free = ~self._chunk_keep
        if int(free.sum()) >= 0.1 * free.numel():  # else too little scene to tell the light
            shift = change[free][::LIGHT_SAMPLE].median(dim=0).values
            self._mean.add_(shift)
            self._mean.add_(change.sub_(shift).mul_(free.unsqueeze(-1)).mul_(rate))
        self._chunk = None

    def thresholds(self, alpha: float = DEFAULT_ALPHA,
                   sigma_floor: float = DEFAULT_SIGMA_FLOOR) -> tuple[torch.Tensor, torch.Tensor]:
        """(lo, hi) uint8 (H, W, C): background iff lo <= x <= hi in every channel."""
        if self.n == 0:
            raise ValueError("the background model has no reference frames")
        lo = torch.empty(self.shape, dtype=torch.uint8)
        hi = torch.empty(self.shape, dtype=torch.uint8)
        if self._mean is not None:  # adapted: the band is the reference's, made once
            if self._band is None or self._band[0] != (alpha, sigma_floor):
                self._band = ((alpha, sigma_floor), self._bands(alpha, sigma_floor))
            band = self._band[1]
            lo.copy_(torch.ceil(self._mean - band).clamp_(0, 255))
            hi.copy_(torch.floor(self._mean + band).clamp_(0, 255))
            return lo, hi
        h, w, c = self.shape
        step = max(1, CHUNK // (w * c))  # rows at a time: float64 temporaries stay small
        for r in range(0, h, step):
            rows = slice(r, r + step)
            s, sq = self.s[rows].double() / self.n, self.sq[rows].double() / self.n
            std = (sq - s * s).clamp_min(0).sqrt()
            mean = s if self._mean is None else self._mean[rows]
            band = alpha * std.clamp_min(sigma_floor)
            lo[rows] = torch.ceil(mean - band).clamp(0, 255).to(torch.uint8)
            hi[rows] = torch.floor(mean + band).clamp(0, 255).to(torch.uint8)
        return lo, hi

    def _bands(self, alpha: float, sigma_floor: float) -> torch.Tensor:
        """α·max(σ, σ_floor) of the reference, (H, W, C) float32 (made by rows, as above)."""
        band = torch.empty(self.shape, dtype=torch.float32)
        h, w, c = self.shape
        step = max(1, CHUNK // (w * c))
        for r in range(0, h, step):
            rows = slice(r, r + step)
            s, sq = self.s[rows].double() / self.n, self.sq[rows].double() / self.n
            band[rows] = (sq - s * s).clamp_min(0).sqrt().clamp_min(sigma_floor).mul(alpha)
        return band


def foreground(frames: torch.Tensor, lo: torch.Tensor, hi: torch.Tensor,
               scratch: dict | None = None) -> torch.Tensor:
    """(B, H, W, C) uint8 -> (B, H, W) bool: some channel lies outside [lo, hi] (Eq. 3).

    With a `scratch` dict the intermediate and the result are written into buffers kept
    there from call to call (fresh 640x480 batches cost page faults on every call); the
    result is then overwritten by the next call with the same scratch.
    """
    b, h, w, c = frames.shape
    outside = _buffer(scratch, "outside", frames.shape, torch.uint8)
    torch.sub(frames, lo, out=outside).gt_(hi - lo)  # uint8 0/1; the subtraction wraps
    fg = _buffer(scratch, "fg", (b, h, w), torch.uint8)
    if c == 1:
        fg.copy_(outside[..., 0])
    else:  # faster than .any(-1) over 3 channels
        torch.bitwise_or(outside[..., 0], outside[..., 1], out=fg)
        for k in range(2, c):
            fg.bitwise_or_(outside[..., k])
    return fg.view(torch.bool)  # the values are 0/1: a reinterpretation, not a copy


def _buffer(scratch: dict | None, name: str, shape: tuple[int, ...],
            dtype: torch.dtype) -> torch.Tensor:
    if scratch is None:
        return torch.empty(shape, dtype=dtype)
    buf = scratch.get(name)
    if buf is None or buf.shape != shape:
        buf = scratch[name] = torch.empty(shape, dtype=dtype)
    return buf
