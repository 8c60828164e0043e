"""One way to get a body: `load_body(spec) -> LoadedBody`, whatever `spec` names.

`spec` is a content pack (its folder, its `manifest.json` or a bare `.bdp`), a model file that
one of `BODY_READERS` reads (chosen by the file's suffix: VRML97 and X3D are converted on the
fly), a `Body` (passed through), or None: the built-in avatar. Every caller goes through here:
`snhc.load_body`, the `snhc` commands' `--body`, headless rendering, the window, the exports
and the BVH retargeter. A new model format is one more entry in `BODY_READERS`: a function
from the path to the body and its diagnostics.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields
from pathlib import Path

from snhc.content.arguments import path_argument
from snhc.content.diagnostics import Diagnostic
from snhc.content.errors import SourceError
from snhc.content.model import Body

X3D_SUFFIXES = (".x3d", ".x3d.gz", ".x3dz")
VRML_SUFFIXES = (".wrl", ".wrl.gz", ".wrz", *X3D_SUFFIXES)  # what convert reads

BodyReader = Callable[[Path], tuple[Body, list[Diagnostic]]]


@dataclass(repr=False, eq=False)
class LoadedBody(Body):
    """A Body with what loading it found: every function that takes a Body takes it as it is.

    `diagnostics` are the reader's warnings (a pack has none); `source` is the file or folder
    it came from (None for a Body passed in)."""

    diagnostics: tuple[Diagnostic, ...] = ()
    source: Path | None = None

    @classmethod
    def of(cls, body: Body, diagnostics: list[Diagnostic] | tuple[Diagnostic, ...] = (),
           source: Path | None = None) -> LoadedBody:
        """`body` with its diagnostics (the body's parts are shared, not copied)."""
        parts = {f.name: getattr(body, f.name) for f in fields(Body)}
        return cls(**parts, diagnostics=tuple(diagnostics), source=source)

    def __repr__(self) -> str:
        count = len(self.diagnostics)
        return f"{super().__repr__()[:-1]}; {count} diagnostic{'' if count == 1 else 's'}>"


def _converted(path: Path) -> tuple[Body, list[Diagnostic]]:
    from snhc.content.convert import convert

    conversion = convert(path)
    return conversion.body, conversion.diagnostics


def _pack(path: Path) -> tuple[Body, list[Diagnostic]]:
    from snhc.content.pack import load_pack

    return load_pack(path), []


# suffix (lower case) -> reader; a folder is always a pack
BODY_READERS: dict[str, BodyReader] = {
    **dict.fromkeys(VRML_SUFFIXES, _converted),
    ".bdp": _pack,
    ".json": _pack,  # a pack's manifest.json
}


def body_reader(path: Path) -> BodyReader | None:
    """The reader for `path` by its suffix (the longest that matches), None if none does."""
    name = path.name.lower()
    for suffix in sorted(BODY_READERS, key=len, reverse=True):
        if name.endswith(suffix):
            return BODY_READERS[suffix]
    return None


def load_body(spec: str | Path | Body | None = None) -> LoadedBody:
    """The body `spec` names, with what loading it found (see the module docstring).

    Raises SourceError for a path that does not exist or that no reader takes, ParseError for
    a malformed file (file, line, column), SnhcError for a pack that does not hold together.
    """
    if isinstance(spec, LoadedBody):
        return spec
    if isinstance(spec, Body):
        return LoadedBody.of(spec)
    if spec is None:
        from snhc.content.pack import DEFAULT_PACK

        path = Path(DEFAULT_PACK)
    else:
        path = path_argument(spec, "body")
    if not path.exists():
        raise SourceError(f"{path}: no such body (give a content pack, a .wrl or a .x3d)")
    reader = _pack if path.is_dir() else body_reader(path)
    if reader is None:
        known = ", ".join(sorted(BODY_READERS))
        raise SourceError(f"{path}: not a body snhc reads (a content pack folder, or {known})")
    body, diagnostics = reader(path)
    return LoadedBody.of(body, diagnostics, path)
