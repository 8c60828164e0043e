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
from pathlib import Path

from snhc.content.errors import SnhcError
from snhc.engine.video import (  # noqa: F401  (used by the commands and tests)
    SHEET_COLUMNS,
    SHEET_FRAMES,
    WRITERS,
    Progress,
    build_engine,
    output_kind,
    render_frames,
    sheet_frames,
    write_contact_sheet,
)

CAMERAS = ("front", "side", "three-quarter")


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


