"""What the commands read, opened by the library's one loader and one opener: the body
(`--body`, `content.load.load_body`) and the motions (FILE, `--with`, `engine.sources.
open_source` / `engine.motion.open_motion`). What reading found is printed here and only here:
a warning as `warning: ...` on stderr, a note (the BVH mapping) as `note: ...` on stdout, and
nothing of either with -q.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from snhc.content.printable import printable
from snhc.tools.commands.options import reading

if TYPE_CHECKING:
    from snhc.content.bap import BapClip
    from snhc.content.diagnostics import Diagnostic
    from snhc.content.load import LoadedBody
    from snhc.engine.sources.base import AnimationSource


def report(diagnostics: Iterable[Diagnostic], args: argparse.Namespace) -> None:
    """Print `diagnostics` the commands' one way (nothing with -q)."""
    if getattr(args, "quiet", False):
        return
    for d in diagnostics:
        line = f"{d.severity}: {printable(str(d))}"  # a file's text may hold terminal escapes
        if d.severity == "note":
            print(line, flush=True)
        else:
            print(line, file=sys.stderr, flush=True)


def body(args: argparse.Namespace, *, drawn: bool = True) -> LoadedBody:
    """The `--body` (the built-in avatar without one), its diagnostics reported; `drawn`: it
    must have triangles (a render or a window), not only a skeleton (an export)."""
    from snhc.content.load import load_body
    from snhc.engine.headless import drawable_body

    loaded = drawable_body(args.body) if drawn else load_body(args.body)
    report(loaded.diagnostics, args)
    return loaded


def motion(args: argparse.Namespace, path: str | Path, body: LoadedBody) -> BapClip:
    """The motion file `path` as a clip (a .bvh retargeted onto `body`), with the command's
    reading options; its diagnostics reported."""
    from snhc.engine.motion import open_motion

    clip = open_motion(path, body=body, **reading(args))
    report(clip.diagnostics, args)
    return clip


def sources(args: argparse.Namespace, specs: Sequence[tuple[str | Path, float]],
            body: LoadedBody) -> list[tuple[AnimationSource, float]]:
    """(source, start) for each (spec, start): a motion file with the command's reading
    options (retargeted onto `body` if it needs a body), or NAME:ARG for a source plugin."""
    from snhc.engine.sources import open_source

    opened = []
    for spec, start in specs:
        source = open_source(spec, body=body, **reading(args))
        report(source.diagnostics, args)
        opened.append((source, start))
    return opened


def add_sequence_arguments(parser: argparse.ArgumentParser) -> None:
    """FILE... (one motion, or several played one after another) and --crossfade."""
    parser.add_argument("file", nargs="+", metavar="FILE",
                        help="the motion: a .bap, .bvh or .vrma file (or NAME:ARG for a "
                             "source plugin); several play one after another, crossfading")
    parser.add_argument("--crossfade", type=float, default=None, metavar="S",
                        help="with several FILEs: seconds each crossfades into the next "
                             f"(default {CROSSFADE:g}, or half the shortest clip if shorter)")


CROSSFADE = 0.5  # seconds, between the clips of a sequence when --crossfade is not given


def main_source(args: argparse.Namespace, body: LoadedBody) -> AnimationSource:
    """The FILE (or the FILEs one after another, each crossfading into the next; with --loop
    the last into the first) as one source."""
    opened = [source for source, _ in sources(args, [(f, 0.0) for f in args.file], body)]
    if len(opened) == 1:
        if args.crossfade is not None:
            from snhc.content.errors import ConfigError

            raise ConfigError("--crossfade needs two FILEs or more (it blends one into the next)")
        return opened[0]
    from snhc.engine.mixer import sequence

    fade = args.crossfade
    if fade is None:  # the default fits every clip; a value asked for is checked as given
        shortest = min(s.duration or 0.0 for s in opened)
        fade = min(CROSSFADE, shortest / 2)
    return sequence(opened, fade, loop=bool(getattr(args, "loop", False)))
