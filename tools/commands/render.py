"""Render a motion (.bap, or .bvh or .vrma retargeted onto the body) to a video, a GIF or PNG
frames, headless (no display needed).

  snhc render applause.bap --out out/applause.mp4
  snhc render applause.bap --body nancy.wrl --out out/frames/ --frames 0:30 --camera side
  snhc render applause.bap --out out/applause.gif --contact-sheet
  snhc render sit.bap --unit vreng --layout vreng-old --out out/sit.mp4
  snhc render walk.bvh --fps 30 --out out/walk.mp4       # a 120 fps take as a 30 fps video
  snhc render applause.bap walk.bvh --crossfade 0.5 --out out/both.mp4   # one, then the other
  snhc render demo.bap --crowd 100 --camera three-quarter --out out/crowd.mp4

The output kind follows --out: .mp4 (H.264 through the ffmpeg binary that imageio-ffmpeg
bundles), .gif (exact timing, every frame kept), or a folder (ends with / or exists) of
frame_NNNNN.png. Frame numbers are the file's: a .bap numbered 639..900 renders frames
639..900, --frames 639:641 picks its first two, and PNG names carry them. Frame k is rendered at
exactly k / fps (the deterministic mode), so two runs give the same frames. Outputs are written
to a temporary beside them and appear only when complete (Ctrl-C leaves none; exit 130).
--contact-sheet writes one PNG of evenly spaced frames for a quick look. --crowd N spreads N
characters over the floor instead of standing them side by side: they play FILE and each --with
in turn, looping, each from its own point of its clip, drawn at the level of detail their size
on screen needs (docs/rendering.md).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from snhc.content.errors import SnhcError
from snhc.content.printable import printable
from snhc.engine.crowd import MAX_CROWD
from snhc.engine.headless import first_frame_number, frame_positions
from snhc.engine.loop.headless import render_frames, scene_engine
from snhc.engine.loop.headless.sheet import check_sheet
from snhc.engine.video import check_fps, check_output, check_size, output_kind
from snhc.tools.commands import inputs
from snhc.tools.commands.options import add_scene_arguments


def add_arguments(parser: argparse.ArgumentParser) -> None:
    inputs.add_sequence_arguments(parser)
    add_scene_arguments(parser)
    parser.add_argument("-o", "--out", required=True,
                        help="OUT.mp4, OUT.gif or DIR/ for PNG frames")
    parser.add_argument("--frames", default=None, metavar="A:B",
                        help="frames numbered A (inclusive) to B (exclusive), as the file "
                             "numbers them; A:, :B and a single K work")
    parser.add_argument("--crowd", type=parse_crowd, default=0, metavar="N",
                        help="N characters spread over the floor, playing FILE and each --with "
                             f"in turn from different points of their clips (1 to {MAX_CROWD})")
    parser.add_argument("--contact-sheet", nargs="?", const="", default=None, metavar="PNG",
                        help="also write one PNG of evenly spaced frames "
                             "(default path: OUT-sheet.png, or DIR/contact-sheet.png)")


def parse_crowd(text: str) -> int:
    try:
        count = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--crowd {text!r} is not a number") from None
    if not 1 <= count <= MAX_CROWD:
        raise argparse.ArgumentTypeError(f"--crowd is 1 to {MAX_CROWD} characters, not {count}")
    return count


def parse_frames(text: str | None, total: int | None, first: int = 0) -> range:
    """'a:b', 'a:', ':b' or 'k' in frame numbers (the clip's frame 0 is numbered `first`) ->
    the positions to render, checked by the library's `frame_positions`."""
    if text is None:
        return frame_positions(None, total, first)
    end = None if total is None else first + total
    try:
        if ":" in text:
            a, b = text.split(":", 1)
            start = int(a) if a.strip() else first
            stop = int(b) if b.strip() else end
        else:
            start = int(text)
            stop = start + 1
    except ValueError:
        raise SnhcError(f"--frames {text!r} is not A:B (frame numbers)") from None
    if stop is None:
        raise SnhcError("a live source has no end: give --frames A:B with B")
    return frame_positions(range(start, stop), total, first)


def run(args: argparse.Namespace) -> int:
    out, kind = Path(args.out), output_kind(args.out)
    given = [Path(p) for p in (*args.file, *(f for f, _ in args.also), args.body) if p]
    check_output(out, kind, given)  # everything that can be checked comes before the work
    sheet = sheet_path(out, kind, args.contact_sheet)
    if sheet is not None:
        check_sheet(sheet)
    check_size(kind, args.size)
    body = inputs.body(args)
    main = inputs.main_source(args, body)
    engine = scene_engine(body, [(main, 0.0), *inputs.sources(args, args.also, body)],
                          args.size, args.camera, crowd=args.crowd)
    first = first_frame_number(engine)
    frames = parse_frames(args.frames, engine.frames, first)
    check_fps(kind, engine.fps)
    if args.verbose:  # what the body does with the BAPs it lacks joints for
        print("\n".join(engine.report()))
    # the engine loop starts the sources, draws, writes, and closes them however it ends
    written = render_frames(engine, frames, out, kind, sheet, quiet=args.quiet, first=first)
    if not args.quiet:
        numbers = f"{first + frames.start}..{first + frames.stop - 1}"
        print(f"wrote {printable(str(written))} ({plural(len(frames), 'frame')} {numbers}, "
              f"{args.size[0]}x{args.size[1]}, {engine.fps:g} fps)")
        if sheet is not None:
            print(f"wrote {printable(str(sheet))} (contact sheet)")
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
