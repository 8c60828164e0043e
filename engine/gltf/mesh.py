"""The body's geometry as one skinned glTF mesh: one primitive per material, rigid segments as
weight-1 skin on their joint, seamless skins with their own weights; VRML materials mapped to
metallic-roughness.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from snhc.content.model import Body, Material, Segment
from snhc.engine.gltf.buffer import ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER, BufferBuilder


def material_json(material: Material) -> dict[str, Any]:
    """VRML Material -> glTF metallic-roughness. Diffuse is the base colour, transparency its
    alpha; VRML has no metal, so metallic is 0; roughness comes from the Phong exponent
    n = 128 · shininess as (2 / (n + 2)) ** 0.25 (the Beckmann-Phong match of alpha = roughness²);
    the specular colour and ambient intensity have no place in the core model and are left out."""
    exponent = 128.0 * min(max(material.shininess, 0.0), 1.0)
    alpha = 1.0 - min(max(material.transparency, 0.0), 1.0)
    doc: dict[str, Any] = {
        "name": material.name,
        "pbrMetallicRoughness": {
            "baseColorFactor": [*(_unit(c) for c in material.diffuse), alpha],
            "metallicFactor": 0.0,
            "roughnessFactor": round((2.0 / (exponent + 2.0)) ** 0.25, 6),
        },
    }
    if any(material.emissive):
        doc["emissiveFactor"] = [_unit(c) for c in material.emissive]
    if alpha < 1.0:
        doc["alphaMode"] = "BLEND"
    return doc


def _unit(value: float) -> float:
    return min(max(float(value), 0.0), 1.0)


def add_mesh(buffer: BufferBuilder, body: Body, scale: float) -> dict[str, Any] | None:
    """The mesh (positions × scale), its arrays added to `buffer`; None if the body has no
    triangles."""
    by_material: dict[int, list[Segment]] = {}
    for segment in body.segments:
        if len(segment.triangles) and len(segment.positions):
            by_material.setdefault(segment.material, []).append(segment)
    primitives = [_primitive(buffer, segments, scale, material, len(body.joints))
                  for material, segments in sorted(by_material.items())]
    if not primitives:
        return None
    return {"name": body.name or "body", "primitives": primitives}


def _primitive(buffer: BufferBuilder, segments: list[Segment], scale: float, material: int,
               num_joints: int) -> dict[str, Any]:
    positions = np.concatenate([s.positions for s in segments]).astype(np.float64) * scale
    normals = _unit_normals(np.concatenate([s.normals for s in segments]))
    joints, weights = zip(*(_skin(s) for s in segments), strict=True)
    offsets = np.cumsum([0] + [len(s.positions) for s in segments[:-1]])
    indices = np.concatenate([s.triangles.astype(np.int64) + o
                              for s, o in zip(segments, offsets, strict=True)]).reshape(-1)
    joint_type = np.uint8 if num_joints <= 256 else np.uint16
    index_type = np.uint16 if len(positions) <= 65535 else np.uint32
    attributes = {
        "POSITION": buffer.add(positions.astype(np.float32), target=ARRAY_BUFFER, bounds=True),
        "NORMAL": buffer.add(normals, target=ARRAY_BUFFER),
        "JOINTS_0": buffer.add(np.concatenate(joints).astype(joint_type), target=ARRAY_BUFFER),
        "WEIGHTS_0": buffer.add(np.concatenate(weights), target=ARRAY_BUFFER),
    }
    return {"attributes": attributes, "material": material,
            "indices": buffer.add(indices.astype(index_type), target=ELEMENT_ARRAY_BUFFER)}


def _skin(segment: Segment) -> tuple[np.ndarray, np.ndarray]:
    """(V, 4) joints and float32 weights: the segment's own skin, or weight 1 on its joint."""
    count = len(segment.positions)
    if segment.skin_joints is None or segment.skin_weights is None:
        joints = np.zeros((count, 4), dtype=np.int64)
        joints[:, 0] = segment.joint
        weights = np.zeros((count, 4), dtype=np.float32)
        weights[:, 0] = 1.0
        return joints, weights
    weights = _normalised(segment.skin_weights)
    # glTF wants index 0 wherever the weight is 0 (the source may leave any index there)
    return np.where(weights > 0.0, segment.skin_joints.astype(np.int64), 0), weights


def _normalised(weights: np.ndarray) -> np.ndarray:
    """Weights summing to 1 in float32 arithmetic (the validator checks the stored sum): the
    largest weight takes up what the others leave."""
    w = np.asarray(weights, dtype=np.float64)
    w = (w / w.sum(axis=1, keepdims=True)).astype(np.float32)
    big = np.argmax(w, axis=1)
    rows = np.arange(len(w))
    w[rows, big] = 0.0
    w[rows, big] = np.float32(1.0) - w.sum(axis=1, dtype=np.float32)
    return w


def _unit_normals(normals: np.ndarray) -> np.ndarray:
    """Unit float32 normals; a zero normal (a degenerate face) becomes +Y."""
    n = np.asarray(normals, dtype=np.float64)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(length > 1e-12, n / np.where(length > 1e-12, length, 1.0), [0.0, 1.0, 0.0])
    return n.astype(np.float32)
