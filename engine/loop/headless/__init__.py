"""The headless-to-file backend: a scene drawn offscreen (EGL), read back and written to a video,
a GIF or a folder of PNG frames (`engine.video`), with an optional contact sheet. `snhc
render`, `snhc demo` and `snhc.render()` all go through here.

    engine = scene_engine(body, [(source, 0.0)], (640, 480), "front")   # framed when built
    render_frames(engine, range(engine.frames), Path("out/clip.mp4"), "mp4")

Frames are read back asynchronously (`engine.render.readback.Readback`, a ring of three pixel
buffers) and encoded on a thread of their own (`encoder.Encoder`): frame k - 3 is encoded while
frame k is drawn, and the images are the bytes a synchronous read gives. Outputs appear only
when complete (`snhc.content.outputs`).

Frame numbers: the scene's frame k (shown at k / fps) carries the number `first + k`, where
`first` is the number the main clip's file gives its first frame: PNG names and contact-sheet
labels carry it.
"""

from __future__ import annotations

from collections.abc import Collection
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from snhc.content.outputs import Staged
from snhc.engine.loop.base import Backend, Frame, run
from snhc.engine.loop.headless.encoder import Encoder
from snhc.engine.loop.headless.sheet import sheet_frames, write_contact_sheet
from snhc.engine.loop.timers import FrameTimer
from snhc.engine.render.readback import DEPTH, Readback
from snhc.engine.video import Progress, check_output, open_writer, output_kind

if TYPE_CHECKING:
    from snhc.content.bap import BapClip
    from snhc.content.model import Body
    from snhc.engine.engine import Engine
    from snhc.engine.render.renderer import Renderer
    from snhc.engine.sources.base import AnimationSource


class FileBackend(Backend):
    """Each frame read back from `renderer`'s offscreen image into a ring of `depth` buffers
    and, as it leaves the ring, encoded into `out` (kind mp4, gif or png) on the encoder's
    thread (`encoder.py`); the frames in `picks` are kept for the contact sheet `sheet`.
    Progress on stderr unless `quiet`. `finish` writes the last frames and the sheet and puts
    both in place; `close` without `finish` drops them."""

    def __init__(self, renderer: Renderer, out: Path, kind: str, fps: float, *, total: int,
                 first: int = 0, sheet: Path | None = None, picks: Collection[int] = (),
                 quiet: bool = False, depth: int = DEPTH) -> None:
        self.renderer = renderer
        self.first, self.sheet, self.picks = first, sheet, set(picks)
        self.thumbs: list[tuple[int, np.ndarray]] = []
        self.written: Path | None = None
        self.writer = open_writer(out, fps, renderer.size, kind, first=first)
        try:
            self.readback = Readback(renderer, depth)
            self.bar: Progress | None = Progress(total, label=out.name or str(out), quiet=quiet)
            self.encoder = Encoder(self._encode, depth)
        except BaseException:
            self.writer.abort()
            raise

    def present(self, frame: Frame) -> None:
        for k, rgb in self.readback.push(frame.index):
            self._hand_over(k, rgb)

    def _hand_over(self, k: int, rgb: np.ndarray) -> None:
        if k in self.picks:
            self.thumbs.append((self.first + k, rgb))
        self.encoder.put(k, rgb)
        if self.bar is not None:
            self.bar.update()

    def _encode(self, k: int, rgb: np.ndarray) -> None:  # on the encoder's thread
        self.writer.write(rgb, frame=self.first + k)

    def finish(self) -> None:
        for k, rgb in self.readback.drain():
            self._hand_over(k, rgb)
        self.encoder.join()
        self._close_bar()
        staged = Staged(self.sheet) if self.sheet is not None else None
        try:
            if staged is not None:
                write_contact_sheet(self.thumbs, staged.tmp)
            self.written = self.writer.close()
            if staged is not None:
                staged.commit()
        except BaseException:
            if staged is not None:
                staged.discard()
            raise

    def close(self) -> None:
        if self.written is None:  # failed or interrupted: nothing half-written stays
            self.encoder.stop()
            self._close_bar()
            self.writer.abort()
        self.readback.release()

    def _close_bar(self) -> None:
        if self.bar is not None:
            bar, self.bar = self.bar, None
            bar.close()


def scene_engine(body: Body, entries: list[tuple[AnimationSource, float]],
                 size: tuple[int, int], camera: str, ctx=None, framebuffer=None,
                 crowd: int = 0) -> Engine:
    """An engine drawing into `ctx` (a new headless context if None) with the characters of
    `entries` ((source, start seconds), side by side) on `body`, framed by the `camera` preset
    (the one framing rule, `Engine.frame_camera`); or, with `crowd` > 0, that many characters
    spread over the floor playing the entries in turn (`engine.crowd`), framed as a crowd."""
    from snhc.engine.engine import Engine
    from snhc.engine.headless import check_body
    from snhc.engine.render.renderer import Renderer

    check_body(body)
    if ctx is None:
        from snhc.engine.render.context import headless_context

        ctx = headless_context(size)
    engine = Engine(Renderer(ctx, size, framebuffer=framebuffer))
    if crowd:
        from snhc.engine.crowd import add_crowd, frame_crowd

        add_crowd(engine, body, entries, crowd)
        frame_crowd(engine, camera, aspect=size[0] / size[1])
    else:
        engine.add_lineup(body, entries)
        engine.frame_camera(camera, aspect=size[0] / size[1])
    return engine


def render_frames(engine: Engine, frames: range, out: Path, kind: str,
                  sheet: Path | None = None, quiet: bool = False, first: int = 0,
                  depth: int = DEPTH) -> Path:
    """Render the scene's `frames` (positions) into `out` (kind mp4, gif or png) and the
    contact sheet, if asked, with progress on stderr, through the engine loop (the file
    backend, frames at exactly k / fps). Outputs appear only when complete."""
    renderer = engine.renderer
    assert renderer is not None, "render_frames needs an engine with a renderer"
    picks = set(sheet_frames(frames)) if sheet is not None else set()
    backend = FileBackend(renderer, out, kind, engine.fps, total=len(frames), first=first,
                          sheet=sheet, picks=picks, quiet=quiet, depth=depth)
    run(engine, backend, FrameTimer(frames, engine.fps))
    assert backend.written is not None
    return backend.written


def render_clip(clip: BapClip, body: Body, out: str | Path, *,
                size: tuple[int, int] = (640, 480), camera: str = "front",
                frames: range | slice | None = None, progress: bool = False) -> Path:
    """Render `clip` on `body` to `out` (.mp4, .gif or a folder/ of PNG frames); returns the
    written path. `frames`: a range of the clip's frame numbers (the file's), or a slice of its
    frames by position; None: all."""
    from snhc.engine.headless import check_body, frame_positions
    from snhc.engine.sources.bapfile import BapFileSource

    kind = output_kind(out)  # before Path(), which drops a folder's trailing /
    out = Path(out)
    check_output(out, kind)
    check_body(body)
    first = int(clip.frame_numbers[0]) if clip.num_frames else 0
    chosen = frame_positions(frames, clip.num_frames, first)
    engine = scene_engine(body, [(BapFileSource(clip=clip), 0.0)], size, camera)
    return render_frames(engine, chosen, out, kind, quiet=not progress, first=first)


__all__ = ["FileBackend", "render_clip", "render_frames", "scene_engine"]
