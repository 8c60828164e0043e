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
