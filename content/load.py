"""One way to get a body: a content pack, a model file converted on the fly, or the built-in one."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from snhc.content.errors import SnhcError

if TYPE_CHECKING:
    from snhc.content.model import Body

X3D_SUFFIXES = (".x3d", ".x3d.gz", ".x3dz")
VRML_SUFFIXES = (".wrl", ".wrl.gz", ".wrz", *X3D_SUFFIXES)  # what convert reads


def load_body(spec: str | Path | None) -> tuple[Body, list[str]]:
    """A body from a content pack (None: the built-in one) or a .wrl/.x3d converted on the fly.

    Returns the body and the converter's warnings (empty for a pack).
    """
    from snhc.content.pack import DEFAULT_PACK, load_pack

    path = Path(spec) if spec is not None else Path(DEFAULT_PACK)
    if not path.exists():
        raise SnhcError(f"{path}: no such body (give a content pack, a .wrl or a .x3d)")
    if path.is_file() and path.name.lower().endswith(VRML_SUFFIXES):
        from snhc.content.convert import convert

        conversion = convert(path)
        return conversion.body, list(conversion.warnings)
    return load_pack(path), []
