"""What the project's own .bap generators share (`make_demo_bap`, `make_idle_bap`): masks that
send only what changed, and writing a clip with its comments, checked by reading it back."""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from snhc.content.bap import BapClip, read_bap, write_bap


def changed_masks(values: np.ndarray) -> np.ndarray:
    """(frames, BAPs) masks: frame 0 sets what is not zero, later frames what changed (the
    rest holds its previous value, as every reader of the format does)."""
    masks = np.zeros_like(values, dtype=bool)
    masks[0] = values[0] != 0
    masks[1:] = values[1:] != values[:-1]
    return masks


def write_authored(clip: BapClip, out: Path, comments: tuple[str, ...]) -> int:
    """Write `clip` to `out` with `comments`, read it back (the same values, no warning) and
    say what was written; 0, the generator's exit status."""
    write_bap(clip, out, comments=comments)
    back = read_bap(out)
    assert np.array_equal(back.values, clip.values) and not back.diagnostics
    print(f"wrote {out}: {back.num_frames} frames at {back.fps:g} fps "
          f"({back.duration:.1f} s), {len(back.moving())} BAPs move, {out.stat().st_size} bytes")
    return 0


def generator_main(doc: str, out: Path, build: Callable[[], BapClip], comments: tuple[str, ...],
                   argv: Sequence[str] | None = None) -> int:
    """A generator's command line: `--out` (default `out`), then the clip `build()` makes,
    written with `comments` (`write_authored`)."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--out", type=Path, default=out)
    args = parser.parse_args(argv)
    return write_authored(build(), args.out, comments)
