"""Triangle meshes from VRML geometry: IndexedFaceSet polygons and the four primitives.

Normals follow the paper's rule: a face normal is the cross product of two edge vectors of
the triangle, and a vertex normal is the plain average of the unit normals of the faces that
share the vertex. VRML's `creaseAngle` limits that average to faces whose normals are less
than the crease angle apart from the face in question, so sharp edges stay sharp; the vertex
is split wherever its corners end up with different normals.

Everything here works in the node's local frame; `Mesh.transformed` takes it to the body frame.
The modules: `mesh` (the Mesh), `polygons` (ear clipping and its budget; quads and convex
polygons in bulk), `normals` (crease angles, welding), `faceset` (IndexedFaceSet), `primitives`.
"""

from snhc.content.geometry.faceset import MAX_EAR_CLIP, indexed_face_set, polygon_normals
from snhc.content.geometry.mesh import Mesh, concat, empty_mesh, face_normals, smooth_mesh, unit
from snhc.content.geometry.normals import MAX_SMOOTH_FACES, corner_normals, weld
from snhc.content.geometry.polygons import (
    MAX_EAR_CLIP_WORK,
    Work,
    WorkLimit,
    convex_polygons,
    fans,
    triangulate_polygon,
    triangulate_quads,
)
from snhc.content.geometry.primitives import box, cone, cylinder, sphere

__all__ = [
    "MAX_EAR_CLIP", "MAX_EAR_CLIP_WORK", "MAX_SMOOTH_FACES", "Mesh", "Work", "WorkLimit", "box",
    "concat", "cone", "convex_polygons", "corner_normals", "cylinder", "empty_mesh",
    "face_normals", "fans", "indexed_face_set", "polygon_normals", "smooth_mesh", "sphere",
    "triangulate_polygon", "triangulate_quads", "unit", "weld",
]
