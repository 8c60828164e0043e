"""A clip as an animation source (the `bap` plugin of the `snhc.sources` group): a `.bap` file,
or any motion `engine.motion.open_motion` reads into a clip (a .bvh retargeted onto a body)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from snhc.engine.sources.base import AnimationSource

if TYPE_CHECKING:
    from snhc.content.bap import BapClip
    from snhc.engine.pose import ClipBinding, JointGraph


class BapFileSource(AnimationSource):
    """Reads the file once; each `bind(graph)` precomputes that body's per-frame rotations."""

    def __init__(self, path: str | Path | None = None, *, clip: BapClip | None = None) -> None:
        """The clip given, or the one `open_motion(path)` reads (default reading options; a
        .bvh onto the built-in avatar): `engine.sources.open_source` takes options."""
        if clip is None:
            if path is None:
                raise TypeError("BapFileSource needs a path or a clip")
            from snhc.engine.motion import open_motion

            clip = open_motion(path)
        self.clip = clip
        self.diagnostics = tuple(clip.diagnostics)
        self.path = Path(path) if path is not None else None
        self.name = self.path.name if self.path is not None else (clip.name or "clip")
        self.fps = float(clip.fps)
        self.frames = int(len(clip.values))
        # A clip of F frames lasts F frame periods: frame F-1 is shown for 1/fps, then the
        # loop wraps to frame 0 (or playback holds the last frame).
        self.duration: float | None = self.frames / self.fps

    def bind(self, graph: JointGraph) -> ClipBinding:
        from snhc.engine.pose import ClipBinding

        return ClipBinding(self.clip, graph)
