"""Which glTF joints are which H-Anim joints: the VRM humanoid bone map when the file has one
(VRM 0.x `VRM`, VRM 1.0 `VRMC_vrm`), else the rig name families of `content.rigs`.

Torso and neck joints (SPINE / NECK roles) are named after the built-in avatar's vertebra at
the nearest relative height between the root and the skull base, in order, each used once:
Mixamo's Spine, Spine1, Spine2 become vl5, vl4, vt10 on Michelle; the first neck joint is
always vc7, the lowest, so that a neck BAP never folds into the torso (docs/avatars.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache

import numpy as np

from snhc.content.gltf.document import Document
from snhc.content.gltf.rig import ancestors
from snhc.content.rigs import FAMILIES, NECK, SPINE, VRM0_BONES, VRM1_BONES, map_names, normalise

ROOT = "HumanoidRoot"
TORSO = tuple(f"vl{i}" for i in range(5, 0, -1)) + tuple(f"vt{i}" for i in range(12, 0, -1))
CERVICAL = tuple(f"vc{i}" for i in range(7, 0, -1))
# without these there is no humanoid to animate
REQUIRED = (ROOT, "l_shoulder", "l_elbow", "l_wrist", "r_shoulder", "r_elbow", "r_wrist",
            "l_hip", "l_knee", "l_ankle", "r_hip", "r_knee", "r_ankle")


@dataclass
class Mapping:
    """Node index -> H-Anim joint name (or SPINE/NECK until `name_spine`), and its source."""

    source: str  # "VRM 0.x humanoid", "VRM 1.0 humanoid" or "<family> names"
    joints: dict[int, str]
    left_out: list[int] = field(default_factory=list)  # skin joints with no H-Anim meaning


def vrm_bones(doc: Document) -> tuple[str, dict[str, int]] | None:
    """(version, {bone name: node}) from the VRM extension, or None without one."""
    ext = doc.extensions
    if isinstance(ext.get("VRMC_vrm"), dict):
        bones = ext["VRMC_vrm"].get("humanoid", {}).get("humanBones", {})
        if isinstance(bones, dict):
            return "1.0", {str(b): v["node"] for b, v in bones.items()
                           if isinstance(v, dict) and isinstance(v.get("node"), int)}
    if isinstance(ext.get("VRM"), dict):
        bones = ext["VRM"].get("humanoid", {}).get("humanBones", [])
        if isinstance(bones, list):
            return "0.x", {str(b.get("bone")): b["node"] for b in bones
                           if isinstance(b, dict) and isinstance(b.get("node"), int)}
    return None


def map_joints(doc: Document, names: list[str], candidates: list[int]) -> Mapping:
    """The mapping of `candidates` (skin joint nodes; `names` are every node's names)."""
    vrm = vrm_bones(doc)
    if vrm is not None:
        version, bones = vrm
        table = VRM1_BONES if version == "1.0" else VRM0_BONES
        joints: dict[int, str] = {}
        for bone, node in bones.items():
            role = table.get(normalise(bone))
            if role and isinstance(node, int) and 0 <= node < len(names):
                joints[node] = role
        left = [c for c in candidates if c not in joints]
        return Mapping(f"VRM {version} humanoid", joints, left)
    found = map_names([names[c] for c in candidates], FAMILIES)
    joints = {candidates[i]: role for i, role in found.roles.items()}
    return Mapping(f"{found.family} names", joints,
                   [c for c in candidates if c not in joints])


def infer_root(mapping: Mapping, parents: np.ndarray, candidates: list[int]) -> None:
    """A rig whose names give no root (Rigify's hips bone is `spine`): the nearest skin joint
    above both thighs is the root, in place."""
    if ROOT in mapping.joints.values():
        return
    hips = [n for n, r in mapping.joints.items() if r in ("l_hip", "r_hip")]
    if len(hips) != 2:
        return
    common = [a for a in ancestors(parents, hips[0])
              if a in ancestors(parents, hips[1]) and a in candidates]
    if common:
        mapping.joints[common[0]] = ROOT
        if common[0] in mapping.left_out:
            mapping.left_out.remove(common[0])


def missing(mapping: Mapping) -> list[str]:
    """The REQUIRED joints the mapping lacks."""
    have = set(mapping.joints.values())
    return [j for j in REQUIRED if j not in have]


@cache
def default_skeleton() -> dict[str, tuple[float, float, float]]:
    """The built-in avatar's joint centres: the H-Anim default pose this project plays BAPs
    on (arms down, facing +Z), read once from its pack."""
    from snhc.content.pack import DEFAULT_PACK, load_pack

    body = load_pack(DEFAULT_PACK)
    return {j.name: (float(j.center[0]), float(j.center[1]), float(j.center[2]))
            for j in body.joints}


def name_spine(mapping: Mapping, height: dict[int, float], chain: list[int]) -> None:
    """Give the SPINE / NECK joints vertebra names in place (module docstring). `height` is
    each joint's height along the body's up axis; `chain` the joints from the root up."""
    ref = default_skeleton()
    lo, hi = ref[ROOT][1], ref["skullbase"][1]
    head = next((n for n, r in mapping.joints.items() if r == "skullbase"), None)
    root = next(n for n, r in mapping.joints.items() if r == ROOT)
    top = height[head] if head is not None else max(height[n] for n in chain)
    for role, names in ((SPINE, TORSO), (NECK, CERVICAL)):
        nodes = [n for n in chain if mapping.joints.get(n) == role]
        fractions = [(ref[v][1] - lo) / (hi - lo) for v in names]
        start = 0
        if role == NECK and nodes:  # the lowest neck joint is vc7, so that no neck BAP folds
            mapping.joints[nodes[0]] = names[0]  # into the torso below the shoulders
            nodes, start = nodes[1:], 1
        for node in nodes:
            span = top - height[root]
            f = (height[node] - height[root]) / span if span > 0 else 0.0
            if start >= len(names):
                del mapping.joints[node]
                mapping.left_out.append(node)
                continue
            k = start + int(np.argmin([abs(fractions[i] - f) for i in range(start, len(names))]))
            mapping.joints[node] = names[k]
            start = k + 1
