"""The frame sizes the renderer draws: checked once, here, by the renderer, `snhc.render`,
`snhc.play` and the commands' `--size` alike (this module imports no GL)."""

from __future__ import annotations

import numbers

from snhc.content.errors import ConfigError

MIN_SIDE, MAX_SIDE = 16, 8192  # pixels; 8192 x 8192 is within every GL 3.3 driver's limits


def check_size(size: object, name: str = "size") -> tuple[int, int]:
    """`size` as (width, height) in whole pixels, each MIN_SIDE..MAX_SIDE. A TypeError for
    what is not a pair of integers (1.5 pixels), a ConfigError for a side out of range."""
    sides = _sides(size)
    if sides is None:
        raise TypeError(f"{name} must be (width, height) in whole pixels, not {size!r}")
    width, height = sides
    if not (MIN_SIDE <= width <= MAX_SIDE and MIN_SIDE <= height <= MAX_SIDE):
        raise ConfigError(f"{name} {width}x{height}: each side must be {MIN_SIDE}..{MAX_SIDE} "
                          "pixels")
    return width, height


def _sides(size: object) -> tuple[int, int] | None:
    """Two integers (numpy's too, not bools), or None."""
    if not isinstance(size, tuple | list) or len(size) != 2:
        return None
    if not all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in size):
        return None
    return int(size[0]), int(size[1])
