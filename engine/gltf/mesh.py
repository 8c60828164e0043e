"""The body's geometry as one skinned glTF mesh: one primitive per material, rigid segments as
weight-1 skin on their joint, seamless skins with their own weights; VRML materials mapped to
metallic-roughness; an avatar's glTF materials written back with their base-colour textures
(embedded, PNG or JPEG as read; WebP re-encoded as PNG so that no extension is needed) and
their texture coordinates.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from snhc.content.model import Body, Material, Segment, Texture
from snhc.engine.gltf.buffer import ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER, BufferBuilder

CLAMP, REPEAT, LINEAR, LINEAR_MIPMAP_LINEAR = 33071, 10497, 9729, 9987


def material_json(material: Material, texture: int | None = None) -> dict[str, Any]:
    """VRML Material -> glTF metallic-roughness. Diffuse is the base colour, transparency its
    alpha; VRML has no metal, so metallic is 0; roughness comes from the Phong exponent
    n = 128 · shininess as (2 / (n + 2)) ** 0.25 (the Beckmann-Phong match of alpha = roughness²);
    the specular colour and ambient intensity have no place in the core model and are left out.
    An avatar's material (linear colour, read from glTF) keeps its alpha mode, and `texture`
    (an index into `textures`) as its base-colour texture."""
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
    if texture is not None:
        doc["pbrMetallicRoughness"]["baseColorTexture"] = {"index": texture}
    if material.alpha_mode == "MASK":
        doc["alphaMode"] = "MASK"
        doc["alphaCutoff"] = float(material.alpha_cutoff)
    elif alpha < 1.0 or material.alpha_mode == "BLEND":
        doc["alphaMode"] = "BLEND"
    return doc


def add_textures(buffer: BufferBuilder, body: Body, document: dict[str, Any]) -> list[int | None]:
    """The body's base-colour images as embedded images, textures and samplers in `document`;
    returns each material's texture index (None for an untextured one)."""
    images: list[dict[str, Any]] = []
    textures: list[dict[str, Any]] = []
    samplers: list[dict[str, Any]] = []
    index: dict[int, int] = {}  # id(Texture) -> texture index: materials may share one image
    out: list[int | None] = []
    for material in body.materials:
        image = material.texture
        if image is None:
            out.append(None)
            continue
        if id(image) not in index:
            data, mime = _core_image(image)
            images.append({"name": image.name or f"image{len(images)}", "mimeType": mime,
                           "bufferView": buffer.add_bytes(data)})
            wrap = REPEAT if image.repeat else CLAMP
            samplers.append({"magFilter": LINEAR, "minFilter": LINEAR_MIPMAP_LINEAR,
                             "wrapS": wrap, "wrapT": wrap})
            textures.append({"source": len(images) - 1, "sampler": len(samplers) - 1})
            index[id(image)] = len(textures) - 1
        out.append(index[id(image)])
    if textures:
        document.update(images=images, textures=textures, samplers=samplers)
    return out


def _core_image(image: Texture) -> tuple[bytes, str]:
    """PNG and JPEG as they are; anything else (WebP) as PNG."""
    if image.mime in ("image/png", "image/jpeg"):
        return image.data, image.mime
    import io

    from PIL import Image

    out = io.BytesIO()
    with Image.open(io.BytesIO(image.data)) as source:
        source.save(out, "PNG")
    return out.getvalue(), "image/png"


def _unit(value: float) -> float:
    return min(max(float(value), 0.0), 1.0)


def add_mesh(buffer: BufferBuilder, body: Body, scale: float) -> dict[str, Any] | None:
    """The mesh (positions × scale), its arrays added to `buffer`; None if the body has no
    triangles."""
    by_material: dict[int, list[Segment]] = {}
    for segment in body.segments:
        if len(segment.triangles) and len(segment.positions):
            by_material.setdefault(segment.material, []).append(segment)
    textured = {i for i, m in enumerate(body.materials) if m.texture is not None}
    primitives = [_primitive(buffer, segments, scale, material, len(body.joints),
                             material in textured)
                  for material, segments in sorted(by_material.items())]
    if not primitives:
        return None
    return {"name": body.name or "body", "primitives": primitives}


def _primitive(buffer: BufferBuilder, segments: list[Segment], scale: float, material: int,
               num_joints: int, textured: bool = False) -> dict[str, Any]:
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
    if textured:  # a segment without coordinates samples the image's corner
        uvs = [s.uvs if s.uvs is not None else np.zeros((len(s.positions), 2), np.float32)
               for s in segments]
        attributes["TEXCOORD_0"] = buffer.add(np.concatenate(uvs).astype(np.float32),
                                              target=ARRAY_BUFFER)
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
