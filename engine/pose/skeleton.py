"""The standard H-Anim 1.1 joint hierarchy, as facts the fold rule walks.

Every standard joint belongs to exactly one *chain*: a straight run of joints from the trunk
outwards (the spine from vl5 to the skull base, one arm from the sternoclavicular joint to the
wrist, one leg from the hip to the midtarsal joint, one finger, the toes, ...). A BAP whose joint a
model lacks is folded onto another joint of the same chain only (see `fold_target` and
docs/pose.md); chains never share a joint.

Source: the H-Anim 1.1 default skeleton (shared/data/spec/hanim_joints.csv, parent column).
"""

from __future__ import annotations

ROOT = "HumanoidRoot"

_SPINE = (
    [f"vl{i}" for i in range(5, 0, -1)]
    + [f"vt{i}" for i in range(12, 0, -1)]
    + [f"vc{i}" for i in range(7, 0, -1)]
    + ["skullbase"]
)
_FINGERS = ("index", "middle", "ring", "pinky")


def _chains() -> dict[str, tuple[tuple[str, ...], str]]:
    """chain name -> (joints from the trunk outwards, standard parent of the first joint)."""
    chains: dict[str, tuple[tuple[str, ...], str]] = {
        "root": ((ROOT,), ""),
        "pelvis": (("sacroiliac",), ROOT),
        "spine": (tuple(_SPINE), ROOT),
    }
    for s in ("l", "r"):
        chains[f"{s}_eye"] = ((f"{s}_eyeball_joint",), "skullbase")
        chains[f"{s}_arm"] = (
            tuple(f"{s}_{j}" for j in ("sternoclavicular", "acromioclavicular", "shoulder",
                                       "elbow", "wrist")),
            "vt1",
        )
        chains[f"{s}_thumb"] = (tuple(f"{s}_thumb{i}" for i in (1, 2, 3)), f"{s}_wrist")
        for finger in _FINGERS:
            chains[f"{s}_{finger}"] = (tuple(f"{s}_{finger}{i}" for i in range(4)), f"{s}_wrist")
        # The hind- and midfoot joints turn the whole foot; the toes are a chain of their own.
        chains[f"{s}_leg"] = (
            tuple(f"{s}_{j}" for j in ("hip", "knee", "ankle", "subtalar", "midtarsal")),
            "sacroiliac",
        )
        chains[f"{s}_toes"] = ((f"{s}_metatarsal",), f"{s}_midtarsal")
    return chains


CHAINS = _chains()

# joint -> (chain name, position along the chain from the trunk)
CHAIN_OF: dict[str, tuple[str, int]] = {
    joint: (name, i) for name, (joints, _) in CHAINS.items() for i, joint in enumerate(joints)
}


def _parents() -> dict[str, str]:
    parents: dict[str, str] = {}
    for joints, first_parent in CHAINS.values():
        for i, joint in enumerate(joints):
            parents[joint] = joints[i - 1] if i else first_parent
    return parents


STANDARD_PARENT: dict[str, str] = _parents()  # "" for HumanoidRoot
STANDARD_JOINTS: tuple[str, ...] = tuple(STANDARD_PARENT)


def standard_depth(joint: str) -> int:
    """Number of standard ancestors of a standard joint (0 for HumanoidRoot)."""
    depth = 0
    while STANDARD_PARENT[joint]:
        joint = STANDARD_PARENT[joint]
        depth += 1
    return depth


def fold_target(joint: str, present: set[str] | frozenset[str]) -> str | None:
    """The joint of `present` that takes the BAPs of standard `joint` (None: drop them).

    The joint itself if present; else the nearest present ancestor on its chain; else the
    nearest present descendant on its chain (a model whose arm starts at the shoulder takes the
    clavicle rotations there); else None. Non-standard names map only to themselves.
    """
    if joint in present:
        return joint
    if joint not in CHAIN_OF:
        return None
    chain, pos = CHAIN_OF[joint]
    joints = CHAINS[chain][0]
    for candidate in (*reversed(joints[:pos]), *joints[pos + 1 :]):
        if candidate in present:
            return candidate
    return None
