"""H-Anim names: the standard joint and segment names, and the alternative spellings real
models use, mapped onto them.

The standard names are those of H-Anim 1.1 (the humanoid MPEG-4 BAPs are defined on), with
the joint list as in `shared/data/spec/hanim_joints.csv`. A name is resolved in this order
(see docs/hanim-extraction.md):

1. the name exactly as written, if it is standard;
2. with a leading `hanim_` removed (Visage/Nancy DEF names; dork writes it in `name`);
3. case-insensitively against the standard names (`humanoidroot`);
4. through the alias tables below (HAnim 200x / ISO 19774 renames and real-model spellings).

A name that still matches nothing is kept as written and reported as unknown.
"""

from __future__ import annotations

SIDES = ("l_", "r_")
_FINGERS = ("thumb", "index", "middle", "ring", "pinky")


def _sided(names: tuple[str, ...]) -> tuple[str, ...]:
    return tuple(side + n for side in SIDES for n in names)


_SPINE = (
    ("vl5", "vl4", "vl3", "vl2", "vl1")
    + tuple(f"vt{i}" for i in range(12, 0, -1))
    + tuple(f"vc{i}" for i in range(7, 0, -1))
)
_ARM = ("sternoclavicular", "acromioclavicular", "shoulder", "elbow", "wrist")
_HAND = ("thumb1", "thumb2", "thumb3") + tuple(f"{f}{k}" for f in _FINGERS[1:] for k in range(4))
_LEG = ("hip", "knee", "ankle", "subtalar", "midtarsal", "metatarsal")
_FACE = ("eyeball_joint", "eyelid_joint", "eyebrow_joint")

# Every standard H-Anim 1.1 joint (89 body joints plus the face joints).
STANDARD_JOINTS: frozenset[str] = frozenset(
    ("HumanoidRoot", "sacroiliac", "skullbase", "temporomandibular")
    + _SPINE
    + _sided(_ARM + _HAND + _LEG + _FACE)
)

# H-Anim 1.1 site names (end points, not joints).
STANDARD_SITES: frozenset[str] = frozenset(
    ("skull_tip", "sellion", "nuchale", "crotch", "vertex")
    + _sided(tuple(f"{f}_distal_tip" for f in _FINGERS))
)

_SPINE_SEGMENTS = (
    tuple(f"l{i}" for i in range(5, 0, -1))
    + tuple(f"t{i}" for i in range(12, 0, -1))
    + tuple(f"c{i}" for i in range(7, 0, -1))
)
_LIMB_SEGMENTS = (
    "clavicle",
    "scapula",
    "upperarm",
    "forearm",
    "hand",
    "thigh",
    "calf",
    "hindfoot",
    "midproximal",
    "middistal",
    "forefoot",
    "thumb_metacarpal",
    "thumb_proximal",
    "thumb_distal",
    "eyeball",
    "eyelid",
    "eyebrow",
) + tuple(
    f"{f}_{part}" for f in _FINGERS[1:] for part in ("metacarpal", "proximal", "middle", "distal")
)

# Standard segment names. `sacrum` is the HAnim 200x segment of the root (BoxMan, Dilbert).
STANDARD_SEGMENTS: frozenset[str] = frozenset(
    ("pelvis", "sacrum", "skull", "jaw") + _SPINE_SEGMENTS + _sided(_LIMB_SEGMENTS)
)

# Alternative joint spellings → standard name. Sources: HAnim 200x / ISO 19774 (BoxMan and
# NancyNativeTags name the root `humanoid_root`; 19774 LOA examples name ankle, subtalar and
# wrist by their anatomical joints).
JOINT_ALIASES: dict[str, str] = {
    "humanoid_root": "HumanoidRoot",
    **{f"{s}talocrural": f"{s}ankle" for s in SIDES},
    **{f"{s}talocalcaneonavicular": f"{s}subtalar" for s in SIDES},
    **{f"{s}radiocarpal": f"{s}wrist" for s in SIDES},
    **{f"{s}eyeball": f"{s}eyeball_joint" for s in SIDES},
}

# Alternative segment spellings → standard name, each seen in a real model: Dilbert and
# yt_005 (`l_upperleg`, `l_lowerleg`), EPFL joe/SphereMan (`l_clavicule`), SphereMan
# (`l_middistral`).
SEGMENT_ALIASES: dict[str, str] = {
    **{f"{s}upperleg": f"{s}thigh" for s in SIDES},
    **{f"{s}lowerleg": f"{s}calf" for s in SIDES},
    **{f"{s}clavicule": f"{s}clavicle" for s in SIDES},
    **{f"{s}middistral": f"{s}middistal" for s in SIDES},
}


def _resolve(name: str, standard: frozenset[str], aliases: dict[str, str]) -> str | None:
    candidates = [name.strip()]
    if candidates[0].lower().startswith("hanim_"):
        candidates.append(candidates[0][len("hanim_") :])
    lower = {s.lower(): s for s in standard}
    for cand in candidates:
        if cand in standard:
            return cand
        if cand.lower() in lower:
            return lower[cand.lower()]
        if cand in aliases:
            return aliases[cand]
        if cand.lower() in aliases:
            return aliases[cand.lower()]
    return None


def standard_joint_name(name: str) -> str | None:
    """The standard H-Anim joint name for `name`, or None if it is not a known joint name."""
    return _resolve(name, STANDARD_JOINTS, JOINT_ALIASES)


def standard_segment_name(name: str) -> str | None:
    """The standard H-Anim segment name for `name`, or None if it is unknown."""
    return _resolve(name, STANDARD_SEGMENTS, SEGMENT_ALIASES)


def segment_joint(segment: str) -> str | None:
    """The joint a standard segment hangs from in H-Anim 1.1 (`l_thigh` → `l_hip`)."""
    return _SEGMENT_TO_JOINT.get(segment)


def _segment_table() -> dict[str, str]:
    table = {"pelvis": "sacroiliac", "sacrum": "HumanoidRoot", "skull": "skullbase"}
    spine_joints = _SPINE
    for seg, joint in zip(_SPINE_SEGMENTS, spine_joints, strict=True):
        table[seg] = joint
    limb = {
        "clavicle": "sternoclavicular",
        "scapula": "acromioclavicular",
        "upperarm": "shoulder",
        "forearm": "elbow",
        "hand": "wrist",
        "thigh": "hip",
        "calf": "knee",
        "hindfoot": "ankle",
        "midproximal": "subtalar",
        "middistal": "midtarsal",
        "forefoot": "metatarsal",
        "thumb_metacarpal": "thumb1",
        "thumb_proximal": "thumb2",
        "thumb_distal": "thumb3",
        "eyeball": "eyeball_joint",
    }
    for f in _FINGERS[1:]:
        for k, part in enumerate(("metacarpal", "proximal", "middle", "distal")):
            limb[f"{f}_{part}"] = f"{f}{k}"
    for side in SIDES:
        for seg, joint in limb.items():
            table[side + seg] = side + joint
    return table


_SEGMENT_TO_JOINT = _segment_table()
