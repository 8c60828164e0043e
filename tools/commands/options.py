"""Options the commands share, defined once: how a motion is read (--unit, --layout, --fps),
the scene (--with, --body, --size, --camera) and how much is printed (-q, -v). The values are
checked by the library that takes them (`engine.motion.open_motion`, `engine.render.size`,
`engine.render.camera`), not a second time here."""

from __future__ import annotations

import argparse
import math
from typing import Any

MAX_START = 86400.0  # seconds: a --with START beyond a day is a typo, not a plan


def add_reading_arguments(parser: argparse.ArgumentParser, *, fps: bool = True) -> None:
    """--unit / --layout: the .bap reader's options (docs/bap-files.md); --fps (unless
    `fps` is False): a .bvh's resampling rate (docs/interchange.md)."""
    from snhc.content.bap.reader import LAYOUT_NAMES, UNITS

    parser.add_argument("--unit", choices=UNITS, default="standard",
                        help="value unit of the .bap files: standard (1e-5 rad, mm) or vreng "
                             "(VREng's 3.2 unit, 1e5 = 180 deg)")
    parser.add_argument("--layout", choices=LAYOUT_NAMES, default="standard",
                        help="BAP numbering of the .bap files, converted to the standard one: "
                             "n2068 (the 1998 draft), vreng-old (VREng before 2024: root at "
                             "170-175)")
    if fps:
        parser.add_argument("--fps", type=float, default=None, metavar="N",
                            help="a .bvh: resample to N frames per second (default: the "
                                 "file's own rate; a .bap keeps its own)")


def reading(args: argparse.Namespace) -> dict[str, Any]:
    """The reading options as keyword arguments for `open_motion` / `open_source`."""
    options: dict[str, Any] = {"unit": args.unit, "layout": args.layout}
    if getattr(args, "fps", None) is not None:
        options["fps"] = args.fps
    return options


def add_verbosity_arguments(parser: argparse.ArgumentParser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("-q", "--quiet", action="store_true",
                       help="print nothing but errors (no progress, no warnings)")
    group.add_argument("-v", "--verbose", action="store_true",
                       help="also print which joint each BAP drives, and what is folded or "
                            "dropped for this body")


def add_scene_arguments(parser: argparse.ArgumentParser, size: str = "640x480") -> None:
    """The options `snhc render`, `snhc play` and `snhc demo` share."""
    from snhc.engine.render.camera import PRESETS

    parser.add_argument("--with", dest="also", action="append", default=[], type=parse_also,
                        metavar="FILE[@START]",
                        help="one more character beside the first, playing FILE from START "
                             "seconds (repeatable)")
    parser.add_argument("--body", default=None,
                        help="content pack, .wrl or .x3d (default: the built-in avatar)")
    parser.add_argument("--size", default=size, type=parse_size,
                        help=f"WIDTHxHEIGHT in pixels (default {size})")
    parser.add_argument("--camera", default="front", choices=tuple(PRESETS),
                        help="camera preset (default front); the window's mouse moves it")
    add_reading_arguments(parser)
    add_verbosity_arguments(parser)


def parse_size(text: str) -> tuple[int, int]:
    """'640x480' -> (640, 480), checked by the renderer's own `check_size`."""
    from snhc.content.errors import ConfigError
    from snhc.engine.render.size import check_size

    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size {text!r} is not WIDTHxHEIGHT") from None
    try:
        return check_size((w, h))
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def parse_also(text: str) -> tuple[str, float]:
    """'clip.bap@1.5' -> ('clip.bap', 1.5); without '@START' (or with an '@' that is part of
    the name) the start is 0. START must be a finite 0..MAX_START seconds."""
    file, sep, start = text.rpartition("@")
    if not sep:
        return text, 0.0
    try:
        seconds = float(start)
    except ValueError:
        return text, 0.0
    if not (math.isfinite(seconds) and 0.0 <= seconds <= MAX_START):
        raise argparse.ArgumentTypeError(
            f"{text!r}: START must be 0 to {MAX_START:g} seconds, not {start}")
    return file, seconds
