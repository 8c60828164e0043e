"""Headless rendering of a scene to files: the engine built for it, its frames through one
`engine.video` writer, the contact sheet. `snhc render`, `snhc demo` and `snhc.render()` all go
through here.

Frame numbers: the scene's frame k (shown at k / fps) carries the number `first + k`, where
`first` is the number the main clip's file gives its first frame (`first_frame_number`): a
tracked `.bap` numbered 639..900 is rendered as frames 639..900, and `--frames 639:641` picks
its first two. PNG names and contact-sheet labels carry that number.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from snhc.content.errors import ConfigError, OutputError, SnhcError
from snhc.content.load import LoadedBody, load_body
from snhc.engine.video import Progress, check_output, open_writer, output_kind, staging_file

if TYPE_CHECKING:
    from snhc.content.bap import BapClip
    from snhc.content.model import Body
    from snhc.engine.engine import Engine
    from snhc.engine.sources.base import AnimationSource

SHEET_FRAMES = 12
SHEET_COLUMNS = 4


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


def drawable_body(spec: str | Path | Body | None) -> LoadedBody:
    """`load_body(spec)` checked to have something to draw (its diagnostics are the
    caller's to show: the `snhc` commands print them)."""
    body = load_body(spec)
    check_body(body)
    return body


def build_engine(file: str | Path | AnimationSource, body: str | Path | Body | None,
                 size: tuple[int, int], camera: str, ctx=None, framebuffer=None,
                 also: list[tuple[str, float]] | tuple = (),
                 **reading: Any) -> tuple[Engine, AnimationSource]:
    """Engine + renderer with a character playing `file` (a spec for
    `engine.sources.open_source`, or an open source) on `body` (loaded by `drawable_body`),
    and one more per (spec, start) in `also`, side by side; `reading` are open_source's
    reading options for the files named."""
    from snhc.engine.sources import open_source

    loaded = drawable_body(body)
    main = open_source(file, body=loaded, **reading) if isinstance(file, str | Path) else file
    entries = [(main, 0.0),
               *((open_source(f, body=loaded, **reading), start) for f, start in also)]
    engine = scene_engine(loaded, entries, size, camera, ctx, framebuffer)
    return engine, main


def scene_engine(body: Body, entries: list[tuple[AnimationSource, float]],
                 size: tuple[int, int], camera: str, ctx=None, framebuffer=None) -> Engine:
    """An engine drawing into `ctx` (a new headless context if None) with the characters of
    `entries` ((source, start seconds), side by side) on `body`, framed by the `camera` preset."""
    from snhc.engine.engine import Engine
    from snhc.engine.render.renderer import Renderer

    check_body(body)
    if ctx is None:
        from snhc.engine.render.context import headless_context

        ctx = headless_context(size)
    engine = Engine(Renderer(ctx, size, framebuffer=framebuffer))
    engine.add_lineup(body, entries)
    engine.frame_camera(camera, aspect=size[0] / size[1])
    return engine


def render_clip(clip: BapClip, body: Body, out: str | Path, *,
                size: tuple[int, int] = (640, 480), camera: str = "front",
                frames: range | slice | None = None, progress: bool = False) -> Path:
    """Render `clip` on `body` to `out` (.mp4, .gif or a folder/ of PNG frames); returns the
    written path. `frames`: a range of the clip's frame numbers (the file's), or a slice of its
    frames by position; None: all."""
    from snhc.engine.sources.bapfile import BapFileSource

    kind = output_kind(out)  # before Path(), which drops a folder's trailing /
    out = Path(out)
    check_output(out, kind)
    check_body(body)
    first = int(clip.frame_numbers[0]) if clip.num_frames else 0
    chosen = frame_positions(frames, clip.num_frames, first)
    engine = scene_engine(body, [(BapFileSource(clip=clip), 0.0)], size, camera)
    engine.start()
    try:
        return render_frames(engine, chosen, out, kind, quiet=not progress, first=first)
    finally:
        engine.close()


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


def render_frames(engine: Engine, frames: range, out: Path, kind: str,
                  sheet: Path | None = None, quiet: bool = False, first: int = 0) -> Path:
    """Render the scene's `frames` (positions) into `out` (kind mp4, gif or png) and the
    contact sheet, if asked, with progress on stderr. Outputs appear only when complete."""
    renderer = engine.renderer
    assert renderer is not None, "render_frames needs an engine with a renderer"
    picks = set(sheet_frames(frames)) if sheet is not None else set()
    thumbs: list[tuple[int, np.ndarray]] = []
    staged: Path | None = None
    writer = open_writer(out, engine.fps, renderer.size, kind, first=first)
    try:  # from here on, Ctrl-C or a failure leaves nothing half-written behind
        bar = Progress(len(frames), label=out.name or str(out), quiet=quiet)
        try:
            for k in frames:
                rgb = engine.render_frame(k)
                writer.write(rgb, frame=first + k)
                if k in picks:
                    thumbs.append((first + k, rgb))
                bar.update()
        finally:
            bar.close()
        if sheet is not None:
            staged = staging_file(sheet)
            write_contact_sheet(thumbs, staged)
        path = writer.close()
        if sheet is not None and staged is not None:
            os.replace(staged, sheet)
    except BaseException:
        writer.abort()
        if staged is not None:
            staged.unlink(missing_ok=True)
        raise
    return path


def sheet_frames(frames: range, count: int = SHEET_FRAMES) -> list[int]:
    """Up to `count` evenly spaced frames, first and last included."""
    n = min(count, len(frames))
    return sorted({frames[int(round(i))] for i in np.linspace(0, len(frames) - 1, n)})


def check_sheet(path: Path) -> None:
    """Raise OutputError unless the contact sheet can be written as the PNG file `path`."""
    if path.suffix.lower() != ".png":
        raise OutputError(f"--contact-sheet {path}: the contact sheet is a .png file")
    check_output(path, "sheet")


def write_contact_sheet(thumbs: list[tuple[int, np.ndarray]], path: Path,
                        columns: int = SHEET_COLUMNS) -> Path:
    """A grid of half-size frames, each labelled with its frame number."""
    from PIL import Image, ImageDraw

    if not thumbs:
        raise SnhcError("no frames for the contact sheet")
    h, w = thumbs[0][1].shape[:2]
    tw, th = max(w // 2, 1), max(h // 2, 1)
    columns = min(columns, len(thumbs))
    rows = -(-len(thumbs) // columns)
    sheet = Image.new("RGB", (columns * tw, rows * th), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    for i, (k, rgb) in enumerate(thumbs):
        x, y = (i % columns) * tw, (i // columns) * th
        sheet.paste(Image.fromarray(rgb).resize((tw, th), Image.Resampling.BILINEAR), (x, y))
        draw.text((x + 4, y + 4), f"frame {k}", fill=(0, 0, 0))
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        sheet.save(path, format="PNG")
    except OSError as exc:
        raise OutputError(f"{path}: cannot write: {exc.strerror or exc}") from None
    return path
