"""What a headless render plays and which frames: the body (`drawable_body`: `load_body`
checked to have something to draw), what to render (`frame_positions`) and its frame
numbering. The scene itself is built and rendered to files by the engine loop's file backend
(`snhc.engine.loop.headless`: `scene_engine` from a body and sources opened by
`engine.sources.open_source`, `render_frames`, `render_clip`).

Frame numbers: the scene's frame k (shown at k / fps) carries the number `first + k`, where
`first` is the number the main clip's file gives its first frame (`first_frame_number`): a
tracked `.bap` numbered 639..900 is rendered as frames 639..900, and `--frames 639:641` picks
its first two. PNG names and contact-sheet labels carry that number.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from snhc.content.errors import ConfigError, SnhcError
from snhc.content.load import LoadedBody, load_body

if TYPE_CHECKING:
    from snhc.content.model import Body
    from snhc.engine.engine import Engine


def first_frame_number(engine: Engine) -> int:
    """The number of the scene's frame 0: the main clip's first frame number (0 if none)."""
    for _, _, anim in engine.characters():
        clip = getattr(anim.source, "clip", None)
        if clip is not None and clip.num_frames:
            return int(clip.frame_numbers[0])
        return 0
    return 0


def check_body(body: Body) -> None:
    """SnhcError unless the body has triangles; where loading found Inline files missing (the
    usual reason: joe's BParts/*.wrl), the error says which."""
    if not any(len(s.triangles) for s in body.segments):
        missing = [d.message for d in getattr(body, "diagnostics", ())
                   if d.code == "hanim/inline-missing"]
        why = f": {missing[0]}" if missing else ""
        raise SnhcError(f"{body.name or 'the body'}: has no triangles to draw{why}")


def drawable_body(spec: str | Path | Body | None) -> LoadedBody:
    """`load_body(spec)` (a pack, a .wrl/.x3d, a .glb/.gltf/.vrm avatar; None: the built-in
    one) checked to have something to draw (its diagnostics are the caller's to show: the
    `snhc` commands print them)."""
    body = load_body(spec)
    check_body(body)
    return body


def frame_positions(frames: range | slice | None, total: int | None, first: int = 0) -> range:
    """The scene positions to render: `frames` is a range of frame numbers (the scene's frame
    0 is numbered `first`), a slice of positions, or None (all `total`; a live source, whose
    `total` is None, needs a range). Checked here for `snhc.render` and `snhc render` alike."""
    if frames is None or isinstance(frames, slice):
        if total is None:
            raise ConfigError("a live source has no end: give the frames to render (A:B)")
        picked = range(total)[frames or slice(None)]
        if not picked:
            raise ConfigError(f"frames {frames} select none of the clip's {total}")
        return picked
    if not isinstance(frames, range):
        raise TypeError(f"frames must be a range of the file's frame numbers or a slice, not "
                        f"{type(frames).__name__}")
    chosen = range(frames.start - first, frames.stop - first, frames.step)
    what = f"frames {frames.start}:{frames.stop}"
    if not chosen:
        raise ConfigError(f"{what} selects no frames (B must be greater than A)")
    if chosen.start < 0 or (total is not None and chosen.stop > total):
        end = "" if total is None else first + total
        raise ConfigError(f"{what} are outside the clip's frames {first}:{end}")
    return chosen
