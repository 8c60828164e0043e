"""The rest-pose rule: an avatar's bind pose turned into the H-Anim default pose at load time.

BAPs are rotations away from the H-Anim default pose (arms hanging, facing +Z); avatars are
bound in a T- or A-pose. So that a clip gives the same limb directions on an avatar as on the
built-in avatar, each limb bone of the avatar is swung (the smallest rotation, about its own
joint) onto the built-in avatar's direction for that bone, top-down:

* upper arm (shoulder -> elbow), forearm (elbow -> wrist), hand (wrist -> middle knuckle, or
  the hand's end), thigh (hip -> knee), shin (knee -> ankle): swung onto the default direction;
* the foot keeps the orientation it was bound with (it stays flat on the floor);
* everything else (torso, neck, head, clavicles, fingers, toes) turns only with its parent.

The bind mesh is re-posed by linear-blend skinning with these transforms, so the result is an
ordinary H-Anim body: every rest rotation the identity, every downstream part unchanged
(docs/avatars.md: the rule, a worked example, and why not a per-joint offset in the binding).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# bone joint -> the joints (first present wins) or "site" its direction points to
SWUNG = {
    **{f"{s}_shoulder": (f"{s}_elbow",) for s in "lr"},
    **{f"{s}_elbow": (f"{s}_wrist",) for s in "lr"},
    **{f"{s}_wrist": (f"{s}_middle1", "site") for s in "lr"},
    **{f"{s}_hip": (f"{s}_knee",) for s in "lr"},
    **{f"{s}_knee": (f"{s}_ankle",) for s in "lr"},
}
KEPT = tuple(f"{s}_ankle" for s in "lr")  # keep their bound world orientation
DEFAULT_TIP = {f"{s}_wrist": f"{s}_middle1" for s in "lr"}  # the built-in avatar's hand


@dataclass
class Repose:
    """Per joint: the swing applied (degrees) and the world transform of the re-pose."""

    world: np.ndarray  # (J, 4, 4) rigid transforms, bind pose -> H-Anim default pose
    swing_degrees: dict[str, float]

    def apply(self, points: np.ndarray, joints: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """Linear-blend skin (V, 3) points with (V, 4) joints and weights."""
        blended = np.einsum("vk,vkab->vab", weights, self.world[joints])  # (V, 4, 4)
        return np.einsum("vab,vb->va", blended[:, :3, :3], points) + blended[:, :3, 3]

    def rotate(self, vectors: np.ndarray, joints: np.ndarray, weights: np.ndarray,
               normalise: bool = True) -> np.ndarray:
        """Directions (normals, morph deltas) by the blended rotations."""
        blended = np.einsum("vk,vkab->vab", weights, self.world[joints][..., :3, :3])
        out = np.einsum("vab,vb->va", blended, vectors)
        if normalise:
            length = np.linalg.norm(out, axis=1, keepdims=True)
            out = np.where(length > 1e-12, out / np.where(length > 1e-12, length, 1), vectors)
        return out


def swing(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation (3x3) taking direction `a` onto direction `b`."""
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    axis = np.cross(a, b)
    s, c = np.linalg.norm(axis), float(np.dot(a, b))
    if s < 1e-12:
        if c > 0:
            return np.eye(3)
        # opposite: a half turn about any axis perpendicular to a
        p = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        p /= np.linalg.norm(p)
        return 2.0 * np.outer(p, p) - np.eye(3)
    k = axis / s
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * kx + (1 - c) * kx @ kx


def default_directions(default: dict[str, tuple[float, float, float]]
                       ) -> dict[str, np.ndarray]:
    """The unit direction of each SWUNG bone in the default pose (joint name -> centre)."""
    out = {}
    for name, tips in SWUNG.items():
        tip = DEFAULT_TIP.get(name) or tips[0]
        if name in default and tip in default:
            d = np.subtract(default[tip], default[name])
            out[name] = d / np.linalg.norm(d)
    return out


def repose(names: list[str], parents: np.ndarray, centres: np.ndarray,
           sites: dict[int, np.ndarray], targets: dict[str, np.ndarray]) -> Repose:
    """The re-pose of a skeleton (body frame, joints in any order with `parents`) that swings
    each SWUNG bone onto `targets[joint]` (a unit direction) and keeps the KEPT joints' world
    orientation; `sites` give a bone's end where SWUNG names a site."""
    index = {n: i for i, n in enumerate(names)}
    count = len(names)
    world = np.broadcast_to(np.eye(4), (count, 4, 4)).copy()
    degrees: dict[str, float] = {}
    for j in _top_down(parents):
        p = int(parents[j])
        parent_world = world[p] if p >= 0 else np.eye(4)
        turn = parent_world[:3, :3]
        name = names[j]
        local = np.eye(3)
        if name in SWUNG:
            tip = _tip(name, index, centres, sites.get(j))
            target = targets.get(name)
            if tip is not None and target is not None:
                current = turn @ (tip - centres[j])
                s = swing(current, target)
                local = turn.T @ s @ turn
                degrees[name] = float(np.degrees(np.arccos(np.clip(
                    np.dot(current / np.linalg.norm(current), target), -1, 1))))
        elif name in KEPT:
            local = turn.T  # world rotation back to the identity: as bound
        m = np.eye(4)
        m[:3, :3] = local
        m[:3, 3] = centres[j] - local @ centres[j]
        world[j] = parent_world @ m
    return Repose(world, degrees)


def _top_down(parents: np.ndarray) -> list[int]:
    depth = np.zeros(len(parents), dtype=int)
    for j in range(len(parents)):
        k = int(parents[j])
        while k >= 0:
            depth[j] += 1
            k = int(parents[k])
    return [int(j) for j in np.argsort(depth, kind="stable")]


def _tip(name: str, index: dict[str, int], centres: np.ndarray,
         site: np.ndarray | None) -> np.ndarray | None:
    for target in SWUNG[name]:
        if target == "site":
            return site
        if target in index:
            return centres[index[target]]
    return None
