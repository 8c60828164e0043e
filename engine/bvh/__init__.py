"""BVH (Biovision Hierarchy) motion files: the writer (.bap -> .bvh) and the reader (.bvh -> .bap).

`writer.write_bvh(clip, body, out)` writes a clip on a body's skeleton; see docs/interchange.md.
`import_bvh(path, body, fps=None)` retargets a .bvh onto a body as a BapClip (`retarget`).
"""

from snhc.engine.bvh.retarget import import_bvh

__all__ = ["import_bvh"]
