"""The main job: the project's own demo animation on the built-in avatar.

Where there is a display it plays in a window, looping (keys as in `snhc play`).
Otherwise, or with --no-window, it renders out/demo.mp4 and a contact sheet
out/demo-sheet.png (each appears only when complete) and prints their paths.
--unit / --layout apply to the --with files (the demo's own file is standard).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from snhc.content.printable import printable
from snhc.tools.commands import inputs
from snhc.tools.commands.options import add_scene_arguments

if TYPE_CHECKING:
    from snhc.content.load import LoadedBody
    from snhc.engine.sources.base import AnimationSource

DEMO_BAP = Path(__file__).resolve().parents[2] / "content" / "default" / "demo.bap"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_scene_arguments(parser)
    parser.add_argument("-o", "--out", default="out", help="folder for demo.mp4 and the contact "
                        "sheet when there is no window (default: out)")
    parser.add_argument("--no-window", action="store_true",
                        help="render to files even where there is a display")


def run(args: argparse.Namespace) -> int:
    from snhc.content.errors import SnhcError
    from snhc.engine.loop.window import has_display

    if not DEMO_BAP.is_file():
        raise SnhcError(f"the demo animation is missing: {DEMO_BAP}")
    if has_display() and not args.no_window:
        try:
            return play_demo(args)
        except SnhcError as exc:  # a display that cannot give us a GL window: fall back
            print(f"demo: no window ({exc}); rendering to files instead", file=sys.stderr)
    return render_demo(args)


def play_demo(args: argparse.Namespace) -> int:
    from snhc.engine.loop.window import play_window

    body, entries = _scene(args)
    (demo, _), *also = entries
    player = play_window(demo, body, size=args.size, camera=args.camera, loop=True, also=also,
                         report=args.verbose)
    if not args.quiet:
        print(f"quit: {player.quit_reason}")
    return 0


def render_demo(args: argparse.Namespace) -> int:
    from snhc.engine.loop.headless import render_frames, scene_engine
    from snhc.engine.loop.headless.sheet import check_sheet
    from snhc.engine.video import check_output
    from snhc.tools.commands.render import plural

    out = Path(args.out) / "demo.mp4"
    sheet = Path(args.out) / "demo-sheet.png"
    check_output(out, "mp4")
    check_sheet(sheet)
    body, entries = _scene(args)
    engine = scene_engine(body, entries, args.size, args.camera)
    if args.verbose:
        print("\n".join(engine.report()))
    frames = range(engine.frames or 0)
    render_frames(engine, frames, out, "mp4", sheet, quiet=args.quiet)
    if not args.quiet:
        print(printable(f"wrote {out} ({plural(len(frames), 'frame')}, {args.size[0]}x"
                        f"{args.size[1]}, {engine.fps:g} fps)"))
        print(f"wrote {printable(str(sheet))} (contact sheet)")
    return 0


def _scene(args: argparse.Namespace) -> tuple[LoadedBody, list[tuple[AnimationSource, float]]]:
    """The body and the characters: the demo (read as the standard file it is), then --with."""
    from snhc.engine.sources import open_source

    body = inputs.body(args)
    return body, [(open_source(DEMO_BAP), 0.0), *inputs.sources(args, args.also, body)]
