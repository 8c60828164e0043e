"""One way to get a body: a content pack, a model file converted on the fly, a rigged glTF/VRM
avatar, or the built-in one."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from snhc.content.errors import SnhcError

if TYPE_CHECKING:
    from snhc.content.model import Body

X3D_SUFFIXES = (".x3d", ".x3d.gz", ".x3dz")
VRML_SUFFIXES = (".wrl", ".wrl.gz", ".wrz", *X3D_SUFFIXES)  # what convert reads
AVATAR_SUFFIXES = (".glb", ".gltf", ".vrm")  # rigged glTF 2.0 / VRM avatars (content/gltf)


def load_body(spec: str | Path | None) -> tuple[Body, list[str]]:
    """A body from a content pack (None: the built-in one), a .wrl/.x3d converted on the fly,
    or a rigged .glb/.gltf/.vrm avatar.

    Returns the body and the loader's warnings (empty for a pack).
    """
    from snhc.content.pack import DEFAULT_PACK, load_pack

    path = Path(spec) if spec is not None else Path(DEFAULT_PACK)
    if not path.exists():
        raise SnhcError(f"{path}: no such body (give a content pack, a .wrl, a .x3d or a "
                        ".glb/.gltf/.vrm avatar)")
    name = path.name.lower()
    if path.is_file() and name.endswith(VRML_SUFFIXES):
        from snhc.content.convert import convert

        conversion = convert(path)
        return conversion.body, list(conversion.warnings)
    if path.is_file() and name.endswith(AVATAR_SUFFIXES):
        from snhc.content.gltf import load_avatar

        avatar = load_avatar(path)
        return avatar.body, list(avatar.warnings)
    return load_pack(path), []
