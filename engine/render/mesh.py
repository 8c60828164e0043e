"""Body → one interleaved vertex buffer and one index buffer (numpy only, no GL).

Every vertex carries its skinning influences: a rigid segment becomes vertices with weight 1
on the segment's joint, so one shader path draws rigid and seamless-skin bodies alike. The
layout is documented in docs/rendering.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from snhc.content.model import Body, Material, Segment

VERTEX_DTYPE = np.dtype([
    ("position", np.float32, 3),
    ("normal", np.float32, 3),
    ("joints", np.uint16, 4),
    ("weights", np.float32, 4),
    ("material", np.uint32),
])
# moderngl buffer format and attribute names for VERTEX_DTYPE, in the same order
VERTEX_FORMAT = "3f 3f 4u2 4f 1u4"
VERTEX_ATTRIBUTES = ("in_position", "in_normal", "in_joints", "in_weights", "in_material")
MATERIAL_TEXELS = 3  # texels per material row in the material texture (see material_table)


@dataclass
class MeshData:
    vertices: np.ndarray  # (V,) VERTEX_DTYPE
    indices: np.ndarray  # (T * 3,) uint32
    materials: np.ndarray  # (M, MATERIAL_TEXELS, 4) float32, see material_table
    num_joints: int
    bounds: np.ndarray  # (2, 3) rest-pose bounds
    opaque_indices: int  # indices[:opaque_indices] are opaque, the rest (see-through) after


def mesh_data(body: Body) -> MeshData:
    """Concatenate the segments of `body` into one vertex and one index array.

    Opaque segments come first so that see-through ones can be drawn after them, blended.
    """
    if not body.joints:
        raise ValueError(f"body {body.name!r} has no joints to skin to")
    n_mat = max(len(body.materials), 1)
    if any(not 0 <= seg.material < n_mat for seg in body.segments):
        raise ValueError(f"body {body.name!r}: a segment uses a material that does not exist")
    see_through = [bool(body.materials and body.materials[s.material].transparency > 0)
                   for s in body.segments]
    order = sorted(range(len(body.segments)), key=lambda i: see_through[i])
    parts, indices, base, opaque = [], [], 0, 0
    for i in order:
        seg = body.segments[i]
        if len(seg.positions) == 0 or len(seg.triangles) == 0:
            continue
        if not see_through[i]:
            opaque += seg.triangles.size
        parts.append(_segment_vertices(seg))
        indices.append(np.asarray(seg.triangles, dtype=np.uint32).reshape(-1) + base)
        base += len(seg.positions)
    vertices = np.concatenate(parts) if parts else np.zeros(0, VERTEX_DTYPE)
    if len(vertices) and int(vertices["joints"].max()) >= len(body.joints):
        raise ValueError(f"body {body.name!r}: a vertex is bound to a joint that does not exist")
    return MeshData(
        vertices=vertices,
        indices=np.concatenate(indices) if indices else np.zeros(0, np.uint32),
        materials=material_table(body.materials),
        num_joints=len(body.joints),
        bounds=body.bounds(),
        opaque_indices=opaque,
    )


def _segment_vertices(seg: Segment) -> np.ndarray:
    n = len(seg.positions)
    v = np.zeros(n, VERTEX_DTYPE)
    v["position"] = seg.positions
    v["normal"] = seg.normals
    if seg.skin_joints is None:
        v["joints"][:, 0] = seg.joint
        v["weights"][:, 0] = 1.0
    else:
        w = np.asarray(seg.skin_weights, dtype=np.float32)
        total = w.sum(axis=1, keepdims=True)
        v["joints"] = seg.skin_joints
        # Renormalise so the blended matrix stays rigid even if a file's weights drift.
        v["weights"] = np.where(total > 0, w / np.where(total > 0, total, 1), [1, 0, 0, 0])
    v["material"] = seg.material
    return v


def material_table(materials: list[Material]) -> np.ndarray:
    """(M, 3, 4) float32 rows: (diffuse, ambient), (specular, shininess), (emissive, alpha).

    A body without materials gets one default grey so that index 0 is always valid.
    """
    mats = materials or [Material()]
    table = np.zeros((len(mats), MATERIAL_TEXELS, 4), np.float32)
    for i, m in enumerate(mats):
        table[i, 0] = (*m.diffuse, m.ambient_intensity)
        table[i, 1] = (*m.specular, m.shininess)
        table[i, 2] = (*m.emissive, 1.0 - m.transparency)
    return table
