"""Reading frames back without waiting for each: a ring of pixel-pack buffers.

`Renderer.read_rgb` stalls until the frame is drawn and copied. To render to a file, the
headless backend instead starts each frame's copy into the next of `depth` GL buffers
(`Renderer.read_into`, moderngl's `Framebuffer.read_into` on a `Buffer`) and takes a frame out
only once `depth` more are queued behind it: by then its copy is long done, so mapping its
buffer does not wait, and the encoder works on frame k - depth while the GL is still drawing
frame k. The images are the bytes `read_rgb` gives (a test compares them).

    ring = Readback(renderer, depth=3)
    for k in frames:
        draw(k)
        for tag, rgb in ring.push(k):     # the frames that leave the ring, oldest first
            write(tag, rgb)
    for tag, rgb in ring.drain():         # the last depth frames
        write(tag, rgb)
    ring.release()
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING, Any

import numpy as np

from snhc.engine.render.renderer import rgb_image

if TYPE_CHECKING:
    import moderngl

    from snhc.engine.render.renderer import Renderer

DEPTH = 3  # frames in flight: one drawn, one being copied, one being encoded


class Readback:
    """A ring of `depth` pixel buffers the size of `renderer`'s image (see the module)."""

    def __init__(self, renderer: Renderer, depth: int = DEPTH) -> None:
        if depth < 1:
            raise ValueError(f"a readback ring holds at least one frame, not {depth}")
        self.renderer = renderer
        self.size = renderer.size
        w, h = self.size
        self._free: list[moderngl.Buffer] = [renderer.ctx.buffer(reserve=w * h * 3)
                                             for _ in range(depth)]
        self._pending: deque[tuple[Any, moderngl.Buffer]] = deque()

    def push(self, tag: Any) -> list[tuple[Any, np.ndarray]]:
        """Start reading the renderer's current image, labelled `tag`; returns the frame that
        had to leave the ring to make room (none while it fills), as (tag, (H, W, 3) uint8)."""
        if self.renderer.size != self.size:
            raise ValueError(f"the renderer is {self.renderer.size}, the ring {self.size}")
        out = [self._take()] if not self._free else []
        buffer = self._free.pop()
        self.renderer.read_into(buffer)
        self._pending.append((tag, buffer))
        return out

    def drain(self) -> list[tuple[Any, np.ndarray]]:
        """Every frame still in the ring, oldest first."""
        return [self._take() for _ in range(len(self._pending))]

    def release(self) -> None:
        for _, buffer in self._pending:
            buffer.release()
        for buffer in self._free:
            buffer.release()
        self._pending.clear()
        self._free.clear()

    def _take(self) -> tuple[Any, np.ndarray]:
        tag, buffer = self._pending.popleft()
        rgb = rgb_image(buffer.read(), self.size)  # maps the buffer: its copy is done by now
        self._free.append(buffer)
        return tag, rgb
