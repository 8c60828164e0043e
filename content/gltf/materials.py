"""glTF materials -> Body materials: the base colour (linear), its texture (sRGB image bytes,
kept as stored), the alpha mode, the emissive colour, roughness as a Phong shininess.

Embedded (bufferView) and external (uri) images are read; PNG and JPEG always, WebP (from
EXT_texture_webp) where Pillow has WebP support. Every image is opened (its header only) at
load time, so an image that will not decode is one line now rather than a failure later.
KHR_texture_transform is baked into the texture coordinates (`uv_transform`).
"""

from __future__ import annotations

import io
import math
from typing import Any

import numpy as np

from snhc.content.gltf.document import Document
from snhc.content.model import Material, Texture

REPEAT = 10497


def read_materials(doc: Document) -> list[Material]:
    """One Material per glTF material (the loader adds glTF's default, white, if a primitive
    has none)."""
    cache: dict[int, Texture] = {}
    return [_material(doc, i, spec, cache) for i, spec in enumerate(doc.list("materials"))]


def _factor(values: Any, size: int, default: float) -> list[float]:
    try:
        out = [float(v) for v in values]
    except (TypeError, ValueError):
        return [default] * size
    return out if len(out) == size and all(math.isfinite(v) for v in out) else [default] * size


def _material(doc: Document, index: int, spec: dict[str, Any],
              cache: dict[int, Texture]) -> Material:
    pbr = spec.get("pbrMetallicRoughness", {}) or {}
    r, g, b, a = (min(max(v, 0.0), 1.0) for v in _factor(pbr.get("baseColorFactor",
                                                                  (1, 1, 1, 1)), 4, 1.0))
    rough = min(max(float(pbr.get("roughnessFactor", 1.0)), 0.05), 1.0)
    metal = min(max(float(pbr.get("metallicFactor", 1.0)), 0.0), 1.0)
    mode = spec.get("alphaMode", "OPAQUE")
    mode = mode if mode in ("OPAQUE", "MASK", "BLEND") else "OPAQUE"
    emissive = tuple(min(max(v, 0.0), 1.0) for v in _factor(spec.get("emissiveFactor",
                                                                     (0, 0, 0)), 3, 0.0))
    info = pbr.get("baseColorTexture")
    texture = _texture(doc, info.get("index"), cache) if isinstance(info, dict) else None
    exponent = 2.0 / rough ** 4 - 2.0  # the inverse of the glTF writer's roughness rule
    dielectric = 0.04 * (1 - metal)
    return Material(
        name=str(spec.get("name") or f"material{index}"),
        diffuse=(r, g, b),
        specular=tuple(dielectric + metal * c for c in (r, g, b)),  # type: ignore[arg-type]
        emissive=emissive,  # type: ignore[arg-type]
        ambient_intensity=0.2,
        shininess=min(exponent / 128.0, 1.0),
        transparency=1.0 - a if mode == "BLEND" else 0.0,
        texture=texture, linear=True, alpha_mode=mode,
        alpha_cutoff=float(spec.get("alphaCutoff", 0.5)),
    )


def _texture(doc: Document, index: Any, cache: dict[int, Texture]) -> Texture | None:
    spec = doc.item("textures", index, "a base colour texture")
    source = spec.get("source")
    webp = (spec.get("extensions") or {}).get("EXT_texture_webp")
    if source is None and isinstance(webp, dict):
        source = webp.get("source")
    if source is None:
        return None
    if source not in cache:
        data, mime, name = doc.image(source)
        _check_decodes(doc, data, mime, source)
        sampler = doc.item("samplers", spec["sampler"]) if "sampler" in spec else {}
        repeat = sampler.get("wrapS", REPEAT) == REPEAT and sampler.get("wrapT", REPEAT) == REPEAT
        cache[source] = Texture(data, mime, name, repeat=repeat)
    return cache[source]


def _check_decodes(doc: Document, data: bytes, mime: str, index: int) -> None:
    from PIL import Image, UnidentifiedImageError, features

    if mime == "image/webp" and not features.check("webp"):
        raise doc.error(f"images[{index}] is WebP (EXT_texture_webp) and this Pillow has no "
                        "WebP support: install a Pillow built with libwebp, or convert the "
                        "textures to PNG (gltf-transform png)")
    try:
        with Image.open(io.BytesIO(data)) as image:
            image.verify()
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as exc:
        raise doc.error(f"images[{index}] ({mime}) does not decode: {exc}") from None


def uv_transform(info: dict[str, Any] | None, uvs: np.ndarray) -> np.ndarray:
    """Texture coordinates with the texture info's KHR_texture_transform baked in."""
    ext = ((info or {}).get("extensions") or {}).get("KHR_texture_transform")
    if not isinstance(ext, dict):
        return uvs
    ox, oy = _factor(ext.get("offset", (0, 0)), 2, 0.0)
    sx, sy = _factor(ext.get("scale", (1, 1)), 2, 1.0)
    angle = float(ext.get("rotation", 0.0))
    c, s = math.cos(angle), math.sin(angle)
    scaled = uvs * np.array([sx, sy], dtype=np.float64)
    u = c * scaled[:, 0] + s * scaled[:, 1] + ox
    v = -s * scaled[:, 0] + c * scaled[:, 1] + oy
    return np.stack([u, v], axis=1)


def texture_coordinates(material: dict[str, Any] | None) -> tuple[int, dict[str, Any] | None]:
    """(TEXCOORD_n index, texture info) the base colour texture of a glTF material reads."""
    info = ((material or {}).get("pbrMetallicRoughness") or {}).get("baseColorTexture")
    if not isinstance(info, dict):
        return 0, None
    ext = (info.get("extensions") or {}).get("KHR_texture_transform") or {}
    index = ext.get("texCoord", info.get("texCoord", 0))
    return (index if isinstance(index, int) else 0), info
