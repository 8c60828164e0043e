"""snhc: MPEG-4 SNHC body animation as a library.

    import snhc
    body = snhc.load_body("nancy.wrl")              # a pack, a .wrl/.x3d, or None: the avatar
    clip = snhc.read_bap("applause.bap")            # or snhc.open_motion("walk.bvh", body=body)
    xyz = snhc.joint_positions(clip, body)          # (frames, joints, 3), model units
    snhc.render(clip, body, "applause.mp4")         # .mp4, .gif or a folder of PNG frames

What loading found is returned, never printed: `LoadedBody.diagnostics` (what
`load_body` returns), `clip.diagnostics`
(`snhc.Diagnostic`: code, file, line, column, message).

Importing snhc is cheap: each name below loads its module on first use, so `import snhc` pulls
neither OpenGL nor torch. The parts live in `snhc.content` (models, packs, .bap files),
`snhc.engine` (pose, rendering, the player), `snhc.tracker` (the head tracker, needs the
`tracker` extra) and `snhc.tools` (the `snhc` command). See docs/api.md.
"""

from __future__ import annotations

from importlib import import_module
from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

try:
    __version__ = version("snhc")  # pyproject.toml's, the one place the version is written
except PackageNotFoundError:  # run from a checkout that was never installed
    __version__ = "0+unknown"

# public name -> module that defines it
_EXPORTS: dict[str, str] = {
    "load_body": "snhc.content.load",
    "open_motion": "snhc.engine.motion",
    "read_bap": "snhc.content.bap",
    "write_bap": "snhc.content.bap",
    "joint_positions": "snhc.api",
    "export_gltf": "snhc.api",
    "export_bvh": "snhc.api",
    "import_bvh": "snhc.api",
    "render": "snhc.api",
    "play": "snhc.api",
    "Body": "snhc.content.model",
    "LoadedBody": "snhc.content.load",
    "BapClip": "snhc.content.bap",
    "Diagnostic": "snhc.content.diagnostics",
    "SnhcError": "snhc.content.errors",
    "ParseError": "snhc.content.errors",
    "ConfigError": "snhc.content.errors",
    "SourceError": "snhc.content.errors",
    "OutputError": "snhc.content.errors",
    "NoDisplayError": "snhc.content.errors",
    "NoContextError": "snhc.content.errors",
}

__all__ = [
    "BapClip", "Body", "ConfigError", "Diagnostic", "LoadedBody", "NoContextError",
    "NoDisplayError", "OutputError", "ParseError", "SnhcError", "SourceError", "__version__",
    "export_bvh", "export_gltf", "import_bvh", "joint_positions", "load_body", "open_motion",
    "play", "read_bap", "render", "write_bap",
]

if TYPE_CHECKING:
    from snhc.api import (
        export_bvh,
        export_gltf,
        import_bvh,
        joint_positions,
        play,
        render,
    )
    from snhc.content.bap import BapClip, read_bap, write_bap
    from snhc.content.diagnostics import Diagnostic
    from snhc.content.errors import (
        ConfigError,
        NoContextError,
        NoDisplayError,
        OutputError,
        ParseError,
        SnhcError,
        SourceError,
    )
    from snhc.content.load import LoadedBody, load_body
    from snhc.content.model import Body
    from snhc.engine.motion import open_motion


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'snhc' has no attribute {name!r}")
    value = getattr(import_module(module), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
