"""Describe a .bap animation file: its header, duration, which BAPs move (by name) with their
ranges in degrees (rotations) or mm (translations), and the problems found.

A file that fails the strict reader is described from a lenient read, after the error, and
the exit status is 1 (0 when it reads cleanly; warnings are listed as problems). A warning
that suggests unit='vreng' or layout='vreng-old' means: try --unit vreng / --layout vreng-old.

A .bvh or .vrma is described as the BAPs it becomes, retargeted onto --body (the built-in
avatar by default) as every command opens it; the mapping note is among the problems.

Example: snhc bap-info ../shared/data/bap/vreng_2020/sit.bap --unit vreng --layout vreng-old
         snhc bap-info ../shared/data/bvh/cmu_walk.bvh --body nancy.wrl
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from snhc.content.bap import BAPS, BapClip, read_bap
from snhc.content.errors import ConfigError, ParseError
from snhc.content.printable import printable
from snhc.tools.commands.options import add_reading_arguments, reading


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", help="the .bap file (or a .bvh or .vrma: the BAPs it becomes)")
    parser.add_argument("--lenient", action="store_true",
                        help="skip malformed frames (with a warning) instead of failing")
    parser.add_argument("--body", default=None,
                        help="a .bvh or .vrma: the body it is retargeted onto (default: the "
                             "built-in avatar)")
    add_reading_arguments(parser, fps=False)


def describe(clip: BapClip) -> list[str]:
    """The report's lines (without the problems)."""
    lines = [
        f"{clip.source}",
        f"  version {clip.version}, {clip.nbaps} BAPs per mask, sequence {clip.name!r}",
        f"  {clip.fps:g} fps, {clip.num_frames} frames"
        + ("" if clip.declared_frames is None else f" (header: {clip.declared_frames})")
        + f", {clip.duration:.2f} s",
    ]
    if clip.num_frames:
        lines.append(f"  frame numbers {clip.frame_numbers[0]}..{clip.frame_numbers[-1]}")
    moving = clip.moving()
    lines.append(f"  moving BAPs: {len(moving)}")
    si = clip.si_values()
    for n in moving:
        bap = BAPS[n - 1]
        column = si[:, n - 1]
        if bap.kind == "rotation":
            low, high, unit = np.degrees(column.min()), np.degrees(column.max()), "deg"
        elif bap.kind == "translation":
            low, high, unit = column.min() * 1e3, column.max() * 1e3, "mm"
        else:
            low, high, unit = column.min(), column.max(), "units"
        masked = int(clip.masks[:, n - 1].sum())
        lines.append(f"    {n:3d} {bap.name:<28} {low:9.2f} .. {high:9.2f} {unit:<5} "
                     f"({masked} frames set)")
    return lines


def run(args: argparse.Namespace) -> int:
    options = reading(args)
    failed = None
    if Path(args.file).suffix.lower() in (".bvh", ".vrma"):
        clip = _retargeted(args, options)
    elif args.body is not None:
        raise ConfigError(f"{args.file}: --body applies to a .bvh or .vrma (a .bap's BAPs are "
                          "the same on every body)")
    else:
        clip, failed = _read(args, options)
    print("\n".join(describe(clip)))
    problems = [d for d in clip.diagnostics if d.severity != "note"]
    print("  problems:" + ("" if problems else " none"))
    for found in problems:  # about this one file: its name is the report's first line
        print(f"    - {printable(found.message)}")
    for found in clip.diagnostics:
        if found.severity == "note":  # what a .bvh's or .vrma's joints were mapped to
            print(f"  note: {printable(found.message)}")
    return 1 if failed else 0


def _retargeted(args: argparse.Namespace, options: dict) -> BapClip:
    from snhc.content.load import load_body
    from snhc.engine.motion import open_motion

    return open_motion(args.file, body=load_body(args.body), lenient=args.lenient, **options)


def _read(args: argparse.Namespace, options: dict) -> tuple[BapClip, ParseError | None]:
    failed = None
    try:
        clip = read_bap(args.file, lenient=args.lenient, **options)
    except ParseError as exc:
        failed = exc
        clip = read_bap(args.file, lenient=True, **options)  # still raises on a broken header
        if clip.num_frames == 0:  # nothing readable to describe (a .fap file, say)
            raise
        print(f"error: {exc}\n(the file is described from a lenient read)")
    return clip, failed
