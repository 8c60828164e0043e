"""glTF 2.0 export: a clip on a body as one skinned mesh with one animation (docs/interchange.md).

    from snhc.engine.gltf import export_gltf
    export_gltf(clip, body, "applause.glb")      # or .gltf (JSON) + .bin beside it
"""

from snhc.engine.gltf.export import export_gltf

__all__ = ["export_gltf"]
