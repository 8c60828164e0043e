"""From the walk's segment records to the Body's segments, and the placement check."""

from __future__ import annotations

import numpy as np

from snhc.content import geometry
from snhc.content.diagnostics import Diagnostic
from snhc.content.hanim.walk import JointRec, SegmentRec
from snhc.content.model import Segment


def to_segment(name: str, joint: int, material: int, mesh: geometry.Mesh,
               skin_joints: np.ndarray | None = None,
               skin_weights: np.ndarray | None = None) -> Segment:
    """A Body segment holding `mesh` in the body's float32 / uint32 arrays."""
    return Segment(
        name=name,
        joint=joint,
        material=material,
        positions=mesh.positions.astype(np.float32),
        normals=mesh.normals.astype(np.float32),
        triangles=mesh.triangles.astype(np.uint32),
        face_normals=mesh.face_normals.astype(np.float32),
        skin_joints=None if skin_joints is None else skin_joints.astype(np.uint16),
        skin_weights=None if skin_weights is None else skin_weights.astype(np.float32),
    )


def rigid_segments(rec: SegmentRec) -> list[Segment]:
    """One Segment per material of an H-Anim segment (a piece keeps one material)."""
    by_material: dict[int, list[geometry.Mesh]] = {}
    for piece in rec.pieces:
        by_material.setdefault(piece.material, []).append(piece.mesh)
    if not by_material:  # an empty segment (e.g. its Inline was not found) still exists
        return [to_segment(rec.name, rec.joint, 0, geometry.empty_mesh())]
    out = []
    for k, (material, meshes) in enumerate(by_material.items()):
        name = rec.name if k == 0 else f"{rec.name}.{k + 1}"
        out.append(to_segment(name, rec.joint, material, geometry.concat(meshes)))
    return out


def placement_warnings(segments: list[Segment], joints: list[JointRec]) -> list[Diagnostic]:
    """Rigid segments lying far from the joint they move with (a likely authoring error)."""
    pts = [s.positions for s in segments if len(s.positions)]
    if not pts:
        return []
    allp = np.concatenate(pts)
    limit = 0.3 * float(np.ptp(allp[:, 1]) or 1.0)
    out = []
    for s in segments:
        if s.skin_joints is not None or not len(s.positions):
            continue
        lo, hi = s.positions.min(axis=0), s.positions.max(axis=0)
        center = joints[s.joint].center
        gap = float(np.linalg.norm(np.maximum(0, np.maximum(lo - center, center - hi))))
        if gap > limit:
            out.append(Diagnostic(
                "hanim/segment-far", f"segment {s.name!r} lies {gap:.3f} units from its joint "
                f"{joints[s.joint].name!r} (kept where the file puts it)"))
    return out
