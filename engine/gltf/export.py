"""`export_gltf(clip, body, out)`: the glTF document, joints as nodes, the skin and the asset.

snhc's body frame (+Y up, facing +Z) is glTF's frame, so no axis changes; lengths are scaled
from model units to metres by the body's `metres_per_unit` (glTF's unit is the metre).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from snhc.content.bap import BapClip
from snhc.content.errors import OutputError, SnhcError
from snhc.content.model import Body
from snhc.engine.gltf.animation import add_animation
from snhc.engine.gltf.buffer import BufferBuilder, write_gltf
from snhc.engine.gltf.mesh import add_mesh, material_json
from snhc.engine.pose import JointGraph


def export_gltf(clip: BapClip, body: Body, out: str | Path,
                progress: Callable[[int], None] | None = None) -> list[Path]:
    """Write the clip on the body to OUT.glb, or OUT.gltf + OUT.bin. `progress(n)` is called as
    frames are posed. Another suffix is refused before the work. Returns the paths written."""
    if Path(out).suffix.lower() not in (".glb", ".gltf"):
        raise OutputError(f"{out}: a glTF file ends with .glb or .gltf (BVH is export_bvh's)")
    if clip.num_frames == 0:
        raise SnhcError(f"{clip.source or clip.name or 'clip'}: the animation has no frames")
    if not clip.fps > 0:
        raise SnhcError(f"{clip.source or clip.name or 'clip'}: frame rate {clip.fps} is not "
                        "positive")
    graph = JointGraph.from_body(body)
    scale = float(body.metres_per_unit)
    buffer = BufferBuilder()
    nodes = joint_nodes(body, scale)
    document: dict[str, Any] = {"asset": asset(body), "scene": 0, "nodes": nodes}
    skeleton = int(graph.roots[0])
    if len(graph.roots) > 1:  # a skin's joints need one common root: an untransformed node
        nodes.append({"name": "skeleton", "children": [int(r) for r in graph.roots]})
        skeleton = len(nodes) - 1
    top = [skeleton]
    mesh = add_mesh(buffer, body, scale)
    if mesh is not None:
        document["meshes"] = [mesh]
        document["materials"] = [material_json(m) for m in body.materials]
        document["skins"] = [skin(buffer, body, scale, skeleton)]
        nodes.append({"name": mesh["name"], "mesh": 0, "skin": 0})  # at the scene root, as
        top.insert(0, len(nodes) - 1)  # glTF wants for a skinned mesh (its transform unused)
    document["scenes"] = [{"name": body.name or "body", "nodes": top}]
    document["animations"] = [add_animation(buffer, clip, graph, scale, progress)]
    return write_gltf(document, buffer, Path(out))


def joint_nodes(body: Body, scale: float) -> list[dict[str, Any]]:
    """One node per joint, in body order: rest translation from the parent's centre (metres),
    identity rotation (H-Anim rest frames are parallel to the body frame)."""
    centers = body.centers * scale
    parents = body.parents
    nodes: list[dict[str, Any]] = []
    for j, joint in enumerate(body.joints):
        offset = centers[j] - (centers[parents[j]] if parents[j] >= 0 else 0.0)
        node: dict[str, Any] = {"name": joint.name, "translation": [float(v) for v in offset]}
        children = [int(c) for c in np.flatnonzero(parents == j)]
        if children:
            node["children"] = children
        nodes.append(node)
    return nodes


def skin(buffer: BufferBuilder, body: Body, scale: float, skeleton: int) -> dict[str, Any]:
    """All joints, with inverse bind matrices T(−c) (column-major: translation in 12..14)."""
    count = len(body.joints)
    matrices = np.tile(np.eye(4, dtype=np.float32).reshape(16), (count, 1))
    matrices[:, 12:15] = -body.centers * scale
    return {"name": body.name or "body", "joints": list(range(count)), "skeleton": skeleton,
            "inverseBindMatrices": buffer.add(matrices, matrix=True)}


def asset(body: Body) -> dict[str, Any]:
    """glTF's asset: version, generator, and the model's licence text as `copyright`."""
    from snhc import __version__

    doc: dict[str, Any] = {"version": "2.0", "generator": f"snhc {__version__}"}
    text = copyright_text(body.provenance)
    if text:
        doc["copyright"] = text
    if body.provenance:
        doc["extras"] = {"provenance": dict(body.provenance)}
    return doc


def copyright_text(provenance: dict[str, str]) -> str:
    """'title, by author. copyright. Licence: license. Usage: usage.' from what the model says."""
    parts = []
    title, author = provenance.get("title", ""), provenance.get("author", "")
    if title or author:
        parts.append(", by ".join(p for p in (title, author) if p) + ".")
    if provenance.get("copyright"):
        parts.append(provenance["copyright"].rstrip(".") + ".")
    for key, label in (("license", "Licence"), ("usage", "Usage")):
        value = provenance.get(key, "")
        if value and value != provenance.get("copyright"):
            parts.append(f"{label}: {value}")
    return " ".join(parts)
