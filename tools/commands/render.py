"""Render a .bap file to a video, a GIF or PNG frames, headless (no display needed).

  snhc render applause.bap --out out/applause.mp4
  snhc render applause.bap --body nancy.wrl --out out/frames/ --frames 0:30 --camera side
  snhc render applause.bap --out out/applause.gif --contact-sheet

The output kind follows --out: .mp4 (H.264 through the ffmpeg binary that imageio-ffmpeg
bundles), .gif (pillow), or a folder (ends with / or exists) of frame_NNNNN.png. Frame k is
rendered at exactly k / fps (the deterministic mode), so two runs give the same frames.
--contact-sheet writes one PNG of evenly spaced frames for a quick look.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from content.errors import SnhcError

CAMERAS = ("front", "side", "three-quarter")
SHEET_FRAMES = 12
SHEET_COLUMNS = 4


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="the .bap animation file (or NAME:ARG for a source plugin)")
    add_scene_arguments(parser)
    parser.add_argument("--out", required=True, help="OUT.mp4, OUT.gif or DIR/ for PNG frames")
    parser.add_argument("--frames", default=None, metavar="A:B",
                        help="frames A (inclusive) to B (exclusive), as a Python slice")
    parser.add_argument("--contact-sheet", nargs="?", const="", default=None, metavar="PNG",
                        help="also write one PNG of evenly spaced frames "
                             "(default path: OUT-sheet.png, or DIR/contact-sheet.png)")


def add_scene_arguments(parser: argparse.ArgumentParser, size: str = "640x480") -> None:
    """The options `snhc render`, `snhc play` and `snhc demo` share."""
    parser.add_argument("--with", dest="also", action="append", default=[], type=parse_also,
                        metavar="FILE.bap[@START]",
                        help="one more character beside the first, playing FILE from START "
                             "seconds (repeatable)")
    parser.add_argument("--body", default=None,
                        help="content pack, .wrl or .x3d (default: the built-in avatar)")
    parser.add_argument("--size", default=size, type=parse_size,
                        help=f"WIDTHxHEIGHT in pixels (default {size})")
    parser.add_argument("--camera", default="front", choices=CAMERAS,
                        help="camera preset (default front); the window's mouse moves it")


def parse_size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size {text!r} is not WIDTHxHEIGHT") from None
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise argparse.ArgumentTypeError(f"size {text!r}: each side must be 16..8192 pixels")
    return w, h


def parse_also(text: str) -> tuple[str, float]:
    """'clip.bap@1.5' -> ('clip.bap', 1.5); without '@START' the start is 0."""
    file, sep, start = text.rpartition("@")
    if sep:
        try:
            return file, float(start)
        except ValueError:
            pass
    return text, 0.0


def parse_frames(text: str | None, total: int | None) -> range:
    """'a:b', 'a:', ':b' or 'k' -> the frames to render, checked against the clip's length."""
    if text is None:
        if total is None:
            raise SnhcError("a live source has no end: give --frames A:B")
        return range(total)
    try:
        if ":" in text:
            a, b = text.split(":", 1)
            start = int(a) if a.strip() else 0
            stop = int(b) if b.strip() else total
        else:
            start = int(text)
            stop = start + 1
    except ValueError:
        raise SnhcError(f"--frames {text!r} is not A:B (frame numbers)") from None
    if stop is None:
        raise SnhcError("a live source has no end: give --frames A:B with B")
    if stop <= start:
        raise SnhcError(f"--frames {text!r} selects no frames (B must be greater than A)")
    if start < 0 or (total is not None and stop > total):
        raise SnhcError(f"--frames {text!r} is outside the clip's frames 0:{total}")
    return range(start, stop)


def build_engine(file: str, body_spec: str | None, size: tuple[int, int], camera: str,
                 ctx=None, framebuffer=None, quiet: bool = False,
                 also: list[tuple[str, float]] = ()):
    """Engine + renderer with a character playing `file` on the chosen body (and one more per
    (file, start) in `also`, side by side)."""
    from engine.app import Engine, load_body
    from engine.render.renderer import Renderer
    from engine.sources import open_source

    entries = [(open_source(file), 0.0), *((open_source(f), start) for f, start in also)]
    source = entries[0][0]
    body, warnings = load_body(body_spec)
    if ctx is None:
        from engine.render.context import headless_context

        ctx = headless_context(size)
    renderer = Renderer(ctx, size, framebuffer=framebuffer)
    engine = Engine(renderer)
    engine.add_lineup(body, entries)
    engine.frame_camera(camera, aspect=size[0] / size[1])
    if not quiet:
        for w in warnings:
            print(f"warning: {w}", file=sys.stderr)
    return engine, source


def run(args: argparse.Namespace) -> int:
    out, kind = Path(args.out), output_kind(args.out)
    if kind == "mp4" and (args.size[0] % 2 or args.size[1] % 2):
        w, h = args.size
        raise SnhcError(f"an .mp4 needs an even width and height, not {w}x{h}")
    engine, source = build_engine(args.file, args.body, args.size, args.camera, also=args.also)
    frames = parse_frames(args.frames, engine.frames)
    print("\n".join(engine.report()))  # what the body does with the BAPs it lacks joints for
    sheet = sheet_path(out, kind, args.contact_sheet)
    engine.start()
    try:
        written = render_frames(engine, frames, out, kind, sheet)
    finally:
        engine.close()
    print(f"wrote {written} ({plural(len(frames), 'frame')}, {args.size[0]}x{args.size[1]}, "
          f"{engine.fps:g} fps)")
    if sheet is not None:
        print(f"wrote {sheet} (contact sheet)")
    return 0


def plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def sheet_path(out: Path, kind: str, option: str | None) -> Path | None:
    if option is None:
        return None
    if option:
        return Path(option)
    if kind == "png":
        return out / "contact-sheet.png"
    return out.with_name(out.stem + "-sheet.png")


def output_kind(text: str) -> str:
    """'png' (a folder: trailing slash or existing), 'mp4' or 'gif', from --out as typed."""
    if text.endswith(("/", "\\")) or Path(text).is_dir():
        return "png"
    suffix = Path(text).suffix.lower()
    if suffix in (".mp4", ".gif"):
        return suffix[1:]
    raise SnhcError(f"--out {text}: give a .mp4, a .gif or a folder (ending with /)")


def render_frames(engine, frames: range, out: Path, kind: str,
                  sheet: Path | None = None) -> Path:
    """Render `frames` into `out` (kind mp4, gif or png), with a progress bar on stderr."""
    writer = WRITERS[kind](out, engine.fps)
    picks = set(sheet_frames(frames)) if sheet is not None else set()
    thumbs: list[tuple[int, np.ndarray]] = []
    bar = Progress(len(frames), label=out.name or str(out))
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
