"""BVH (Biovision Hierarchy) motion files: the writer (.bap -> .bvh) and the reader (.bvh -> .bap).

`writer.write_bvh(clip, body, out)` writes a clip on a body's skeleton; see docs/interchange.md.
"""
