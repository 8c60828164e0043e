"""Headless rendering of a clip to a file: the engine built for it, frame writers (.mp4, .gif,
PNG frames), the contact sheet and the progress line. `snhc render`, `snhc demo` and
`snhc.render()` all go through here.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from snhc.content.errors import SnhcError

if TYPE_CHECKING:
    from snhc.content.bap import BapClip
    from snhc.content.model import Body

SHEET_FRAMES = 12
SHEET_COLUMNS = 4


def render_clip(clip: BapClip, body: Body, out: str, *, size: tuple[int, int] = (640, 480),
                camera: str = "front", frames: range | slice | None = None,
                progress: bool = False) -> Path:
    """Render `clip` on `body` to `out` (see `output_kind`); returns the written path."""
    import io

    from snhc.engine.app import Engine
    from snhc.engine.render.context import headless_context
    from snhc.engine.render.renderer import Renderer
    from snhc.engine.sources.bapfile import BapFileSource

    kind = output_kind(out)
    ctx = headless_context(size)
    engine = Engine(Renderer(ctx, size))
    engine.add_lineup(body, [(BapFileSource(clip=clip), 0.0)])
    engine.frame_camera(camera, aspect=size[0] / size[1])
    total = engine.frames or 0
    if frames is None:
        frames = range(total)
    elif isinstance(frames, slice):
        frames = range(total)[frames]
    if not frames or frames.start < 0 or frames.stop > total:
        raise SnhcError(f"frames {frames.start}:{frames.stop} are outside the clip's 0:{total}")
    engine.start()
    try:
        stream = sys.stderr if progress else io.StringIO()
        return render_frames(engine, frames, Path(out), kind, stream=stream)
    finally:
        engine.close()


def build_engine(file: str, body_spec: str | None, size: tuple[int, int], camera: str,
                 ctx=None, framebuffer=None, quiet: bool = False,
                 also: list[tuple[str, float]] = ()):
    """Engine + renderer with a character playing `file` on the chosen body (and one more per
    (file, start) in `also`, side by side)."""
    from snhc.engine.app import Engine, load_body
    from snhc.engine.render.renderer import Renderer
    from snhc.engine.sources import open_source

    entries = [(open_source(file), 0.0), *((open_source(f), start) for f, start in also)]
    source = entries[0][0]
    body, warnings = load_body(body_spec)
    if ctx is None:
        from snhc.engine.render.context import headless_context

        ctx = headless_context(size)
    renderer = Renderer(ctx, size, framebuffer=framebuffer)
    engine = Engine(renderer)
    engine.add_lineup(body, entries)
    engine.frame_camera(camera, aspect=size[0] / size[1])
    if not quiet:
        for w in warnings:
            print(f"warning: {w}", file=sys.stderr)
    return engine, source


def output_kind(text: str) -> str:
    """'png' (a folder: trailing slash or existing), 'mp4' or 'gif', from --out as typed."""
    if text.endswith(("/", "\\")) or Path(text).is_dir():
        return "png"
    suffix = Path(text).suffix.lower()
    if suffix in (".mp4", ".gif"):
        return suffix[1:]
    raise SnhcError(f"--out {text}: give a .mp4, a .gif or a folder (ending with /)")


def render_frames(engine, frames: range, out: Path, kind: str,
                  sheet: Path | None = None, stream=None) -> Path:
    """Render `frames` into `out` (kind mp4, gif or png), with a progress bar on stderr."""
    writer = WRITERS[kind](out, engine.fps)
    picks = set(sheet_frames(frames)) if sheet is not None else set()
    thumbs: list[tuple[int, np.ndarray]] = []
    bar = Progress(len(frames), label=out.name or str(out), stream=stream)
    try:
        for k in frames:
            rgb = engine.render_frame(k)
            writer.write(k, rgb)
            if k in picks:
                thumbs.append((k, rgb))
            bar.update()
    finally:
        writer.close()
        bar.close()
    if sheet is not None:
        write_contact_sheet(thumbs, sheet)
    return writer.path


def sheet_frames(frames: range, count: int = SHEET_FRAMES) -> list[int]:
    """Up to `count` evenly spaced frames, first and last included."""
    n = min(count, len(frames))
    return sorted({frames[int(round(i))] for i in np.linspace(0, len(frames) - 1, n)})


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
    sheet.save(path)
    return path


# -- frame writers ----------------------------------------------------------------------------
class PngWriter:
    def __init__(self, folder: Path, fps: float) -> None:
        self.path = folder
        folder.mkdir(parents=True, exist_ok=True)

    def write(self, k: int, rgb: np.ndarray) -> None:
        from PIL import Image

        Image.fromarray(rgb).save(self.path / f"frame_{k:05d}.png")

    def close(self) -> None:
        pass


class Mp4Writer:
    """H.264 through imageio-ffmpeg's bundled ffmpeg binary (no system ffmpeg needed)."""

    def __init__(self, path: Path, fps: float) -> None:
        import imageio.v2 as imageio

        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = imageio.get_writer(
            str(path), format="FFMPEG", fps=fps, codec="libx264", pixelformat="yuv420p",
            quality=8, macro_block_size=1, ffmpeg_log_level="error")

    def write(self, k: int, rgb: np.ndarray) -> None:
        h, w = rgb.shape[:2]
        if h % 2 or w % 2:  # yuv420p stores colour at half resolution: sides must be even
            raise SnhcError(f"an .mp4 needs an even width and height, not {w}x{h}")
        self._writer.append_data(rgb)

    def close(self) -> None:
        self._writer.close()


class GifWriter:
    """An animated GIF through pillow (frames kept as 8-bit palette images until close)."""

    def __init__(self, path: Path, fps: float) -> None:
        self.path = path
        self.duration_ms = max(int(round(1000 / fps)), 20)  # GIF delays are in 1/100 s
        self._frames = []

    def write(self, k: int, rgb: np.ndarray) -> None:
        from PIL import Image

        self._frames.append(Image.fromarray(rgb).quantize(colors=256, dither=Image.Dither.NONE))

    def close(self) -> None:
        if not self._frames:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        first, *rest = self._frames
        first.save(self.path, save_all=True, append_images=rest, duration=self.duration_ms,
                   loop=0, optimize=False)


WRITERS = {"png": PngWriter, "mp4": Mp4Writer, "gif": GifWriter}


class Progress:
    """A one-line progress bar on stderr (redrawn in place on a terminal, else at quarters)."""

    def __init__(self, total: int, label: str = "", width: int = 30, stream=None) -> None:
        self.total, self.label, self.width = max(total, 1), label, width
        self.stream = stream or sys.stderr
        self.done = 0
        self._tty = getattr(self.stream, "isatty", lambda: False)()
        self._quarter = 0

    def update(self, n: int = 1) -> None:
        self.done += n
        if self._tty:
            self.stream.write("\r" + self.line())
            self.stream.flush()
        elif self.done * 4 // self.total != self._quarter:
            self._quarter = self.done * 4 // self.total
            self.stream.write(self.line() + "\n")

    def line(self) -> str:
        filled = self.width * self.done // self.total
        bar = "#" * filled + "-" * (self.width - filled)
        return f"{self.label} [{bar}] {self.done}/{self.total}"

    def close(self) -> None:
        if self._tty:
            self.stream.write("\n")
