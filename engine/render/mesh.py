"""Body → one interleaved vertex buffer and one index buffer (numpy only, no GL).

Every vertex carries its skinning influences: a rigid segment becomes vertices with weight 1
on the segment's joint, so one shader path draws rigid and seamless-skin bodies alike; and its
texture coordinates (zero where the segment has none). Indices are grouped by base-colour
texture so that each texture is one draw (`MeshData.ranges`); each level of detail is one more
index array over the same vertices, grouped the same way (`MeshData.lods`). The layout is
documented in docs/rendering.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from snhc.content.model import Body, Lod, Material, Segment, Texture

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
class LodDraws:
    """One level's index array over the mesh's vertices and its draws (as `MeshData`'s)."""

    indices: np.ndarray  # (T * 3,) uint32
    ranges: list[tuple[int, int, int]]  # (first index, end index, texture slot or -1)
    opaque_indices: int
    error: float = 0.0  # model units (the level's `Lod.error`; 0 for the full mesh)
    closed: bool = False  # every opaque segment a closed, consistently wound surface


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
    closed: bool = False  # the full mesh's LodDraws.closed
    lods: list[LodDraws] = field(default_factory=list)  # coarser levels, finest first
    joint_boxes: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3)))  # joint_boxes
    joint_used: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))  # (J,)


def _see_through(material: Material) -> bool:
    return material.transparency > 0 or material.alpha_mode == "BLEND"


def mesh_data(body: Body, lods: list[Lod] | None = None) -> MeshData:
    """Concatenate the segments of `body` into one vertex and one index array, and, given
    `lods` (levels of detail drawn: the renderer's `lod` mode), an index array over the same
    vertices for each, and whether each level can have its back faces culled.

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
    order = [i for i in sorted(range(len(body.segments)),
                               key=lambda i: (see_through[i], slots[i]))
             if len(body.segments[i].positions) and len(body.segments[i].triangles)]
    parts, bases, base = [], {}, 0
    for i in order:
        parts.append(_segment_vertices(body.segments[i]))
        bases[i] = base
        base += len(body.segments[i].positions)
    vertices = np.concatenate(parts) if parts else np.zeros(0, VERTEX_DTYPE)
    if len(vertices) and int(vertices["joints"].max()) >= len(body.joints):
        raise ValueError(f"body {body.name!r}: a vertex is bound to a joint that does not exist")

    def draws(triangles: list[np.ndarray]) -> LodDraws:
        """One index array over `vertices` for a triangle list per segment, and its ranges."""
        level = _draws([(triangles[i], bases[i], see_through[i], slots[i]) for i in order])
        level.closed = lods is not None and all(
            see_through[i] or closed_surface(body.segments[i].positions, triangles[i])
            for i in order)
        return level

    full = draws([s.triangles for s in body.segments])
    boxes, used = joint_boxes(vertices, len(body.joints))
    return MeshData(
        vertices=vertices,
        indices=full.indices,
        materials=material_table(body.materials),
        num_joints=len(body.joints),
        bounds=body.bounds(),
        opaque_indices=full.opaque_indices,
        textures=textures,
        ranges=full.ranges,
        closed=full.closed,
        lods=[replace(draws(lod.triangles), error=lod.error) for lod in lods or ()],
        joint_boxes=boxes,
        joint_used=used,
    )


def _draws(parts: list[tuple[np.ndarray, int, bool, int]]) -> LodDraws:
    """The index array of (triangles, vertex base, see-through, texture slot) parts in draw
    order, with one range per run of parts that share see-through and slot."""
    indices: list[np.ndarray] = []
    ranges: list[tuple[int, int, int]] = []
    opaque = count = 0
    last: tuple[bool, int] | None = None  # (see-through, slot) of the last range
    for triangles, base, see_through, slot in parts:
        size = triangles.size
        if size == 0:
            continue
        if not see_through:
            opaque += size
        indices.append(np.asarray(triangles, dtype=np.uint32).reshape(-1) + base)
        if last == (see_through, slot):
            ranges[-1] = (ranges[-1][0], count + size, slot)
        else:
            ranges.append((count, count + size, slot))
            last = (see_through, slot)
        count += size
    return LodDraws(np.concatenate(indices) if indices else np.zeros(0, np.uint32), ranges,
                    opaque)


def closed_surface(positions: np.ndarray, triangles: np.ndarray) -> bool:
    """True if the triangles (vertices welded where positions are equal) make closed surfaces
    wound one way: every edge is met once in each direction. Such a surface seen from outside
    shows only its front faces, so back faces can be culled without changing the picture."""
    if len(triangles) == 0:
        return True
    _, weld = np.unique(np.asarray(positions), axis=0, return_inverse=True)
    t = weld.reshape(-1)[np.asarray(triangles, dtype=np.int64)]
    edges = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    edges = edges[edges[:, 0] != edges[:, 1]]  # a welded sliver has no edge there
    forward = edges[:, 0] * len(positions) + edges[:, 1]
    backward = edges[:, 1] * len(positions) + edges[:, 0]
    unique = np.unique(forward)
    return len(unique) == len(forward) and bool(np.isin(backward, unique).all())


def joint_boxes(vertices: np.ndarray, joints: int) -> tuple[np.ndarray, np.ndarray]:
    """(J, 2, 3) the rest-pose box around the vertices each joint moves (any weight), and (J,)
    whether it moves any. A skinned vertex is a blend of its joints' rigid motions of it, each
    inside that joint's box carried by the joint's matrix, so a posed character lies inside the
    box around its joints' carried boxes (the culling bounds, engine/render/lod.py)."""
    boxes = np.zeros((joints, 2, 3))
    boxes[:, 0], boxes[:, 1] = np.inf, -np.inf
    used = np.zeros(joints, dtype=bool)
    if len(vertices) == 0:
        return np.zeros((joints, 2, 3)), used
    position = vertices["position"].astype(np.float64)
    for k in range(4):
        mine = vertices["weights"][:, k] > 0
        j = vertices["joints"][mine, k].astype(np.int64)
        np.minimum.at(boxes[:, 0], j, position[mine])
        np.maximum.at(boxes[:, 1], j, position[mine])
        used[j] = True
    boxes[~used] = 0.0
    return boxes, used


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
