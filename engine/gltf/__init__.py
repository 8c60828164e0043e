"""glTF 2.0 export: a clip on a body as one skinned mesh with one animation (docs/interchange.md);
VRM Animation out and in (docs/avatars.md).

    from snhc.engine.gltf import export_gltf, export_vrma, import_vrma
    export_gltf(clip, body, "applause.glb")      # or .gltf (JSON) + .bin beside it
    export_vrma(clip, body, "applause.vrma")     # VRMC_vrm_animation, for VRM apps
    clip = import_vrma("idle_loop.vrma", body)   # retargeted onto the body, like a BVH
"""

from snhc.engine.gltf.export import export_gltf
from snhc.engine.gltf.vrma_in import import_vrma
from snhc.engine.gltf.vrma_out import export_vrma

__all__ = ["export_gltf", "export_vrma", "import_vrma"]
