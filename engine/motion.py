"""One way to open a motion file: `open_motion(path, *, body=None, ...) -> BapClip`.

The file's suffix picks its reader from `MOTION_READERS`: a `.bap` is read with the `.bap`
reader's options (`unit`, `layout`, `lenient`; docs/bap-files.md), a `.bvh` is retargeted onto
`body` (`fps` resamples it; docs/interchange.md). Every caller goes through here: `snhc play`,
`render` (and `--with`), `stream`, `export`, `snhc.open_motion` and the API functions that
take a path; `engine.sources.open_source` wraps the clip for the engine. A new motion format
is one more entry: a reader `(path, body, **its options) -> BapClip` and the options it takes.

The reading options are checked here: an option at its default says nothing and every format
accepts it; an option set for a format that does not take it (`unit="vreng"` for a `.bvh`) is
a ConfigError, so no option is ever silently ignored.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from snhc.content.arguments import path_argument, positive_number
from snhc.content.errors import ConfigError, SourceError

if TYPE_CHECKING:
    from snhc.content.bap import BapClip
    from snhc.content.model import Body

MAX_FPS = 1000.0  # a resampling rate beyond this is a typo (and frames by the million)


@dataclass(frozen=True)
class MotionReader:
    """How one motion format is read: `read(path, body, **options)` and the options it takes.
    `body` is what the caller gave (a Body or a spec, None for the built-in avatar): a .bap
    ignores it (its BAPs bind to any body later), a .bvh is retargeted onto it."""

    read: Callable[..., BapClip]
    options: tuple[str, ...]


def _read_bap(path: Path, body: object, *, unit: str, layout: str,
              lenient: bool) -> BapClip:
    from snhc.content.bap import read_bap

    return read_bap(path, unit=unit, layout=layout, lenient=lenient)


def _read_bvh(path: Path, body: Body | str | Path | None, *, fps: float | None) -> BapClip:
    from snhc.engine.bvh import import_bvh

    return import_bvh(path, body, fps=fps)


# suffix (lower case) -> reader
MOTION_READERS: dict[str, MotionReader] = {
    ".bap": MotionReader(_read_bap, ("unit", "layout", "lenient")),
    ".bvh": MotionReader(_read_bvh, ("fps",)),
}
DEFAULTS: dict[str, Any] = {"unit": "standard", "layout": "standard", "lenient": False,
                            "fps": None}


def open_motion(path: str | Path, *, body: Body | str | Path | None = None,
                unit: str = "standard", layout: str = "standard", lenient: bool = False,
                fps: float | None = None) -> BapClip:
    """The motion in `path` as a clip (see the module docstring). `body` (a Body, a
    LoadedBody or a spec for `load_body`; None: the built-in avatar) is what a .bvh is
    retargeted onto; a .bap ignores it. What reading found is in `clip.diagnostics`.

    Raises SourceError for a missing file or a suffix no reader takes, ConfigError for an
    option out of range or one the format does not take, ParseError for a malformed file."""
    path = path_argument(path, "path")
    given = {"unit": unit, "layout": layout, "lenient": lenient, "fps": fps}
    reader = MOTION_READERS.get(path.suffix.lower())
    if reader is None:
        known = " or ".join(sorted(MOTION_READERS))
        raise SourceError(f"{path}: not a motion file snhc reads (give a {known} file)")
    stray = [f"{k}={v:g}" if isinstance(v, float) else f"{k}={v!r}" for k, v in given.items()
             if k not in reader.options and v != DEFAULTS[k]]
    if stray:
        takes = ", ".join(reader.options)
        raise ConfigError(f"{path}: {' and '.join(stray)} does not apply to a "
                          f"{path.suffix.lower()} file (it reads with {takes})")
    if fps is not None:
        given["fps"] = positive_number(fps, "fps", most=MAX_FPS)
    if not path.is_file():
        what = "not a regular file" if path.exists() else "no such motion file"
        raise SourceError(f"{path}: {what}")
    return reader.read(path, body, **{k: given[k] for k in reader.options})
