"""Building a scene to render headless: the sources and the body it plays (`open_animation`,
`drawable_body`), the engine for it (`build_engine`, framed by `engine.loop.headless.scene_engine`)
and its frame numbering. Rendering it to files is the engine loop's file backend
(`snhc.engine.loop.headless`: `render_frames`, `render_clip`).

Frame numbers: the scene's frame k (shown at k / fps) carries the number `first + k`, where
`first` is the number the main clip's file gives its first frame (`first_frame_number`): a
tracked `.bap` numbered 639..900 is rendered as frames 639..900, and `--frames 639:641` picks
its first two. PNG names and contact-sheet labels carry that number.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

from snhc.content.errors import SnhcError

if TYPE_CHECKING:
    from snhc.content.model import Body
    from snhc.engine.engine import Engine
    from snhc.engine.sources.base import AnimationSource

SHEET_FRAMES = 12
SHEET_COLUMNS = 4


def open_animation(spec: str | Path, unit: str = "standard",
                   layout: str = "standard") -> AnimationSource:
    """A source for `spec`: a .bap file read with the reader's `unit` and `layout` options
    (see docs/bap-files.md), or NAME:ARG for a source plugin."""
    from snhc.engine.sources import open_source

    text = str(spec)
    path = Path(text[4:] if text.startswith("bap:") else text)
    if not path.is_file():
        return open_source(spec)  # a plugin, or the one clear line for a missing file
    from snhc.content.bap import read_bap
    from snhc.engine.sources.bapfile import BapFileSource

    return BapFileSource(path, clip=read_bap(path, unit=unit, layout=layout))


def first_frame_number(engine: Engine) -> int:
    """The number of the scene's frame 0: the main clip's first frame number (0 if none)."""
    for _, _, anim in engine.characters():
        clip = getattr(anim.source, "clip", None)
        if clip is not None and clip.num_frames:
            return int(clip.frame_numbers[0])
        return 0
    return 0


def check_body(body: Body) -> None:
    if not any(len(s.triangles) for s in body.segments):
        raise SnhcError(f"{body.name or 'the body'}: has no triangles to draw")


def drawable_body(spec: str | None, quiet: bool = False) -> Body:
    """The body `spec` names (a pack, .wrl or .x3d; None: the built-in avatar), checked to have
    something to draw; its loading warnings go to stderr unless `quiet`."""
    from snhc.content.load import load_body

    body, warnings = load_body(spec)
    check_body(body)
    if not quiet:
        for w in warnings:
            print(f"warning: {w}", file=sys.stderr)
    return body


def build_engine(file: str | Path | AnimationSource, body_spec: str | None,
                 size: tuple[int, int], camera: str,
                 ctx=None, framebuffer=None, quiet: bool = False,
                 also: list[tuple[str, float]] | tuple = (), unit: str = "standard",
                 layout: str = "standard") -> tuple[Engine, AnimationSource]:
    """Engine + renderer with a character playing `file` (a path or spec, or an open source)
    on the chosen body, and one more per (file, start) in `also`, side by side; `unit` and
    `layout` are the reading options of the .bap files named by path."""
    main = open_animation(file, unit, layout) if isinstance(file, str | Path) else file
    entries = [(main, 0.0),
               *((open_animation(f, unit, layout), start) for f, start in also)]
    from snhc.engine.loop.headless import scene_engine

    engine = scene_engine(drawable_body(body_spec, quiet), entries, size, camera, ctx,
                          framebuffer)
    return engine, entries[0][0]
