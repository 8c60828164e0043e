"""Rigged glTF 2.0 and VRM humanoid avatars as bodies (docs/avatars.md).

    from snhc.content.gltf import load_avatar
    avatar = load_avatar("Michelle.glb")     # .glb, .gltf (+ its .bin and images), .vrm
    body = avatar.body                       # an H-Anim Body, textured, in the default pose
    print("\\n".join(avatar.report()))       # what was mapped, merged, turned and swung
"""

from snhc.content.gltf.avatar import SUFFIXES, Avatar, is_avatar_file, load_avatar
from snhc.content.gltf.document import Document

__all__ = ["SUFFIXES", "Avatar", "Document", "is_avatar_file", "load_avatar"]
