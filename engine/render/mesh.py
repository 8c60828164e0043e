"""Body → one interleaved vertex buffer and one index buffer (numpy only, no GL).

Every vertex carries its skinning influences: a rigid segment becomes vertices with weight 1
on the segment's joint, so one shader path draws rigid and seamless-skin bodies alike; and its
texture coordinates (zero where the segment has none). Indices are grouped by base-colour
texture so that each texture is one draw (`MeshData.ranges`). The layout is documented in
docs/rendering.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from snhc.content.model import Body, Material, Segment, Texture

VERTEX_DTYPE = np.dtype([
    ("position", np.float32, 3),
    ("normal", np.float32, 3),
    ("joints", np.uint16, 4),
    ("weights", np.float32, 4),
    ("material", np.uint32),
    ("uv", np.float32, 2),
])
# moderngl buffer format and attribute names for VERTEX_DTYPE, in the same order
VERTEX_FORMAT = "3f 3f 4u2 4f 1u4 2f"
VERTEX_ATTRIBUTES = ("in_position", "in_normal", "in_joints", "in_weights", "in_material",
                     "in_uv")
MATERIAL_TEXELS = 4  # texels per material row in the material texture (see material_table)
ALPHA_MODES = {"OPAQUE": 0.0, "MASK": 1.0, "BLEND": 2.0}


@dataclass
class MeshData:
    vertices: np.ndarray  # (V,) VERTEX_DTYPE
    indices: np.ndarray  # (T * 3,) uint32
    materials: np.ndarray  # (M, MATERIAL_TEXELS, 4) float32, see material_table
    num_joints: int
    bounds: np.ndarray  # (2, 3) rest-pose bounds
    opaque_indices: int  # indices[:opaque_indices] are opaque, the rest (see-through) after
    textures: list[Texture] = field(default_factory=list)  # the distinct base-colour images
    # (first index, end index, texture slot or -1): one draw each, opaque ones first
    ranges: list[tuple[int, int, int]] = field(default_factory=list)


def _see_through(material: Material) -> bool:
    return material.transparency > 0 or material.alpha_mode == "BLEND"


def mesh_data(body: Body) -> MeshData:
    """Concatenate the segments of `body` into one vertex and one index array.

    Opaque segments come first so that see-through ones can be drawn after them, blended;
    within each, segments are grouped by texture (one draw per group).
    """
    if not body.joints:
        raise ValueError(f"body {body.name!r} has no joints to skin to")
    n_mat = max(len(body.materials), 1)
    if any(not 0 <= seg.material < n_mat for seg in body.segments):
        raise ValueError(f"body {body.name!r}: a segment uses a material that does not exist")
    textures: list[Texture] = []
    slot_of = {}  # id(texture) -> slot: materials may share one image
    for m in body.materials:
        if m.texture is not None and id(m.texture) not in slot_of:
            slot_of[id(m.texture)] = len(textures)
            textures.append(m.texture)
    see_through = [bool(body.materials and _see_through(body.materials[s.material]))
                   for s in body.segments]
    slots = [slot_of.get(id(body.materials[s.material].texture), -1) if body.materials else -1
             for s in body.segments]
    order = sorted(range(len(body.segments)), key=lambda i: (see_through[i], slots[i]))
    parts, indices, base, opaque, count = [], [], 0, 0, 0
    ranges: list[tuple[int, int, int]] = []
    last: tuple[bool, int] | None = None  # (see-through, slot) of the last range
    for i in order:
        seg = body.segments[i]
        if len(seg.positions) == 0 or len(seg.triangles) == 0:
            continue
        if not see_through[i]:
            opaque += seg.triangles.size
        parts.append(_segment_vertices(seg))
        indices.append(np.asarray(seg.triangles, dtype=np.uint32).reshape(-1) + base)
        base += len(seg.positions)
        if last == (see_through[i], slots[i]):
            ranges[-1] = (ranges[-1][0], count + seg.triangles.size, slots[i])
        else:
            ranges.append((count, count + seg.triangles.size, slots[i]))
            last = (see_through[i], slots[i])
        count += seg.triangles.size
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
        textures=textures,
        ranges=ranges,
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
    if seg.uvs is not None:
        v["uv"] = seg.uvs
    return v


def material_table(materials: list[Material]) -> np.ndarray:
    """(M, 4, 4) float32 rows: (diffuse, ambient), (specular, shininess), (emissive, alpha),
    (textured 0/1, linear colour 0/1, alpha mode 0 opaque / 1 mask / 2 blend, alpha cutoff).

    A body without materials gets one default grey so that index 0 is always valid.
    """
    mats = materials or [Material()]
    table = np.zeros((len(mats), MATERIAL_TEXELS, 4), np.float32)
    for i, m in enumerate(mats):
        table[i, 0] = (*m.diffuse, m.ambient_intensity)
        table[i, 1] = (*m.specular, m.shininess)
        table[i, 2] = (*m.emissive, 1.0 - m.transparency)
        table[i, 3] = (float(m.texture is not None), float(m.linear),
                       ALPHA_MODES.get(m.alpha_mode, 0.0), m.alpha_cutoff)
    return table
