"""`extract(scene) -> Extraction`: the walk over the humanoid, assembled into a Body with the
report of how it was found (renamings, warnings, counts, sites)."""

from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np

from snhc.content.diagnostics import Diagnostic
from snhc.content.errors import SnhcError
from snhc.content.hanim.humanoid import (
    declared,
    find_humanoids,
    humanoid_body,
    humanoid_name,
    top_joints,
)
from snhc.content.hanim.nodes import label, transform_matrix
from snhc.content.hanim.segments import placement_warnings, rigid_segments
from snhc.content.hanim.skin import skin_segments
from snhc.content.hanim.walk import MAX_DEPTH, Site, Walker
from snhc.content.model import Body, Joint, Material
from snhc.content.vrml.scene import Node, Scene


@dataclass
class Extraction:
    """The body and the report of how it was found."""

    body: Body
    mapped: dict[str, str] = field(default_factory=dict)  # source name -> standard name
    diagnostics: list[Diagnostic] = field(default_factory=list)
    stats: dict[str, float] = field(default_factory=dict)
    sites: list[Site] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)  # Inline URLs whose files were not loaded


def extract(scene: Scene, name: str | None = None) -> Extraction:
    """The Body of the scene's (first) humanoid, with names mapped and a report."""
    # The walk recurses, three frames a level: room for MAX_DEPTH levels wherever it is called.
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, 4 * MAX_DEPTH + 1000))
    try:
        with np.errstate(over="ignore", invalid="ignore"):  # `finite` reports what overflows
            return _extract(scene, name)
    finally:
        sys.setrecursionlimit(old)


def _extract(scene: Scene, name: str | None) -> Extraction:
    warnings: list[Diagnostic] = []
    walker = Walker(warnings)
    humanoids = find_humanoids(scene)
    if len(humanoids) > 1:
        walker.warn("hanim/humanoids", f"{len(humanoids)} humanoids in the file; the first is "
                                       "used")
    humanoid = humanoids[0] if humanoids else None
    if humanoid is not None:
        m = transform_matrix(humanoid)
        roots = humanoid_body(humanoid)
    else:
        m, roots = np.eye(4), top_joints(scene)
        if roots:
            walker.warn("hanim/no-humanoid", "no Humanoid node; using the top-level Joint nodes")
    for node in roots:
        walker.visit(node, m, -1, None)
    if not walker.joints:
        raise SnhcError(f"{scene.file}: no H-Anim humanoid (no Humanoid or Joint node) found")
    if sum(1 for j in walker.joints if j.parent < 0) > 1:
        walker.warn("hanim/roots", "the skeleton has more than one root joint")
    if "HumanoidRoot" not in {j.name for j in walker.joints}:
        walker.warn("hanim/no-root",
                    "no HumanoidRoot joint: root translation BAPs have nothing to move")

    if walker.missing:
        walker.warn("hanim/inline-missing", f"{len(walker.missing)} Inline file(s) not found: "
                    f"their geometry is missing ({missing_list(walker.missing)})")
    nodes = declared(scene)
    warnings += _unused_nodes(nodes, walker)
    segments = [s for rec in walker.segments for s in rigid_segments(rec)]
    segments += [s for rec in walker.loose.values() for s in rigid_segments(rec)]
    if humanoid is not None:
        segments += skin_segments(walker, humanoid, m)
    warnings += placement_warnings(segments, walker.joints)
    materials = walker.materials.table or [Material()]
    body = Body(
        name=name or humanoid_name(humanoid, scene),
        joints=[Joint(j.name, j.parent, j.center, j.source_name) for j in walker.joints],
        segments=segments,
        materials=materials,
    )
    stats: dict[str, float] = {
        "joints": len(body.joints),
        "segments": len(walker.segments),
        "joint_nodes": len(nodes["Joint"]),
        "segment_nodes": len(nodes["Segment"]),
        "pieces": len(segments),
        "skinned": sum(1 for s in segments if s.skin_joints is not None),
        "sites": len(walker.sites),
        "shapes": walker.shapes,
        "two_sided": walker.two_sided,
        "vertices": sum(len(s.positions) for s in segments),
        "triangles": sum(len(s.triangles) for s in segments),
        "materials": len(materials),
        "mapped": len(walker.mapped),
        **{f"skipped_{k}": v for k, v in sorted(walker.skipped.items())},
    }
    return Extraction(body, dict(walker.mapped), warnings, stats, walker.sites, walker.missing)


def missing_list(urls: list[str], shown: int = 4) -> str:
    """'BParts/a.wrl, BParts/b.wrl and 45 more': the first few of the URLs, each once."""
    names = list(dict.fromkeys(u or "(no URL)" for u in urls))
    text = ", ".join(names[:shown])
    return text + (f" and {len(names) - shown} more" if len(names) > shown else "")


def _unused_nodes(nodes: dict[str, list[Node]], walker: Walker) -> list[Diagnostic]:
    """A line per kind for the Joint and Segment nodes outside the humanoid's skeleton."""
    out = []
    for kind, count in (("Joint", len(walker.joints)), ("Segment", len(walker.segments))):
        extra = [n for n in nodes[kind] if id(n) not in walker.found]
        if extra:
            names = ", ".join(label(n) for n in extra[:3])
            out.append(Diagnostic(
                "hanim/unused-nodes",
                f"{len(extra)} of the file's {len(nodes[kind])} {kind} nodes are outside the "
                f"humanoid's skeleton and ignored (e.g. {names}); {count} used"))
    return out
