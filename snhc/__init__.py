"""snhc: MPEG-4 SNHC body animation as a library.

    import snhc
    body = snhc.load_body("nancy.wrl")              # a pack, .wrl/.x3d, .glb/.vrm; None: avatar
    clip = snhc.read_bap("applause.bap")
    xyz = snhc.joint_positions(clip, body)          # (frames, joints, 3), model units
    snhc.render(clip, body, "applause.mp4")         # .mp4, .gif or a folder of PNG frames

Importing snhc is cheap: each name below loads its module on first use, so `import snhc` pulls
neither OpenGL nor torch. The parts live in `snhc.content` (models, packs, .bap files),
`snhc.engine` (pose, rendering, the player), `snhc.tracker` (the head tracker, needs the
`tracker` extra) and `snhc.tools` (the `snhc` command). See docs/api.md.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.2.0"

# public name -> module that defines it
_EXPORTS: dict[str, str] = {
    "load_body": "snhc.api",
    "read_bap": "snhc.api",
    "write_bap": "snhc.content.bap",
    "joint_positions": "snhc.api",
    "export_gltf": "snhc.api",
    "export_bvh": "snhc.api",
    "import_bvh": "snhc.api",
    "export_vrma": "snhc.api",
    "import_vrma": "snhc.api",
    "render": "snhc.api",
    "play": "snhc.api",
    "Body": "snhc.content.model",
    "BapClip": "snhc.content.bap",
    "SnhcError": "snhc.content.errors",
    "ParseError": "snhc.content.errors",
    "ConfigError": "snhc.content.errors",
    "SourceError": "snhc.content.errors",
    "OutputError": "snhc.content.errors",
    "NoDisplayError": "snhc.content.errors",
    "NoContextError": "snhc.content.errors",
}

__all__ = [
    "BapClip", "Body", "ConfigError", "NoContextError", "NoDisplayError", "OutputError",
    "ParseError", "SnhcError", "SourceError", "__version__", "export_bvh", "export_gltf",
    "export_vrma", "import_bvh", "import_vrma", "joint_positions", "load_body",
    "play", "read_bap", "render", "write_bap",
]

if TYPE_CHECKING:
    from snhc.api import (
        export_bvh,
        export_gltf,
        export_vrma,
        import_bvh,
        import_vrma,
        joint_positions,
        load_body,
        play,
        read_bap,
        render,
    )
    from snhc.content.bap import BapClip, write_bap
    from snhc.content.errors import (
        ConfigError,
        NoContextError,
        NoDisplayError,
        OutputError,
        ParseError,
        SnhcError,
        SourceError,
    )
    from snhc.content.model import Body


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'snhc' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
