"""BVH joint names -> H-Anim joints, for the naming families mocap files use.

A family maps a BVH name to a standard H-Anim joint or to one of two roles that depend on the
body: SPINE (a torso joint between the hips and the neck: it takes the body's spine joint at the
nearest relative height, see `retarget`) and NECK (the body's lowest cervical joint). Names are
compared without case and without a `prefix:` (`mixamorig:LeftArm` is `leftarm`). The family
of a file is the one that knows most of its names; "LeftShoulder" is the upper arm in Biovision
files and the clavicle in Mixamo ones, so the family matters.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from snhc.engine.pose.skeleton import STANDARD_JOINTS

SPINE = "<spine>"
NECK = "<neck>"

_SIDES = (("l", "left", "Left"), ("r", "right", "Right"))


def _sided(template: dict[str, str]) -> dict[str, str]:
    """{'{s}Shldr': '{h}_shoulder'} -> lShldr/rShldr (`{s}` l/r), `{S}` Left/Right."""
    out: dict[str, str] = {}
    for bvh, hanim in template.items():
        if "{" not in bvh:
            out[bvh.lower()] = hanim
            continue
        for short, _, long in _SIDES:
            out[bvh.format(s=short, S=long).lower()] = hanim.format(h=short)
    return out


FAMILIES: dict[str, dict[str, str]] = {
    # Daz/Poser skeletons as the CMU conversions use them, and Daz Genesis' Bend joints (its
    # Twist joints are left out: the bone runs on to the next Bend joint)
    "CMU/Daz": _sided({
        "hip": "HumanoidRoot", "abdomen": SPINE, "abdomen2": SPINE, "abdomenLower": SPINE,
        "abdomenUpper": SPINE, "chest": SPINE, "chestLower": SPINE, "chestUpper": SPINE,
        "neck": NECK, "neckLower": NECK, "head": "skullbase",
        "{s}Collar": "{h}_sternoclavicular", "{s}Shldr": "{h}_shoulder",
        "{s}ShldrBend": "{h}_shoulder", "{s}ForeArm": "{h}_elbow", "{s}ForearmBend": "{h}_elbow",
        "{s}Hand": "{h}_wrist", "{s}Thigh": "{h}_hip", "{s}ThighBend": "{h}_hip",
        "{s}Shin": "{h}_knee", "{s}Foot": "{h}_ankle", "{s}Toe": "{h}_metatarsal",
    }),
    # the classic Biovision skeleton and its Up/Low variant
    "Biovision": _sided({
        "Hips": "HumanoidRoot", "Spine": SPINE, "Chest": SPINE, "Chest2": SPINE,
        "Chest3": SPINE, "Neck": NECK, "Head": "skullbase",
        "{S}Collar": "{h}_sternoclavicular", "{S}Shoulder": "{h}_shoulder",
        "{S}UpArm": "{h}_shoulder", "{S}Elbow": "{h}_elbow", "{S}LowArm": "{h}_elbow",
        "{S}Wrist": "{h}_wrist", "{S}Hand": "{h}_wrist", "{S}Hip": "{h}_hip",
        "{S}UpLeg": "{h}_hip", "{S}Knee": "{h}_knee", "{S}LowLeg": "{h}_knee",
        "{S}Ankle": "{h}_ankle", "{S}Foot": "{h}_ankle", "{S}Toe": "{h}_metatarsal",
    }),
    # Mixamo (names usually prefixed `mixamorig:`)
    "Mixamo": _sided({
        "Hips": "HumanoidRoot", "Spine": SPINE, "Spine1": SPINE, "Spine2": SPINE,
        "Spine3": SPINE, "Neck": NECK, "Head": "skullbase",
        "{S}Shoulder": "{h}_sternoclavicular", "{S}Arm": "{h}_shoulder",
        "{S}ForeArm": "{h}_elbow", "{S}Hand": "{h}_wrist", "{S}UpLeg": "{h}_hip",
        "{S}Leg": "{h}_knee", "{S}Foot": "{h}_ankle", "{S}ToeBase": "{h}_metatarsal",
    }),
    # H-Anim names, as `snhc export x.bap -o x.bvh` writes them: every joint is itself
    "H-Anim": {name.lower(): name for name in STANDARD_JOINTS},
}


def normalise(name: str) -> str:
    """'mixamorig:LeftArm' -> 'leftarm'."""
    return name.rsplit(":", 1)[-1].strip().lower()


@dataclass
class NameMap:
    """What a file's joint names mean: BVH joint index -> H-Anim joint or SPINE/NECK role."""

    family: str
    roles: dict[int, str]
    left_out: list[str] = field(default_factory=list)  # BVH joints with no H-Anim meaning


def map_names(names: list[str]) -> NameMap:
    """Pick the family that knows most of `names` and map them; each target is used once."""
    keys = [normalise(n) for n in names]
    scores = {fam: sum(k in table for k in keys) for fam, table in FAMILIES.items()}
    family = max(scores, key=lambda fam: scores[fam])  # ties: the first listed
    table = FAMILIES[family]
    roles: dict[int, str] = {}
    taken: set[str] = set()
    left_out = []
    for index, (name, key) in enumerate(zip(names, keys, strict=True)):
        role = table.get(key)
        if role is None or (role in taken and role != SPINE):  # a second neck: left out
            left_out.append(name)
            continue
        roles[index] = role
        taken.add(role)
    return NameMap(family, roles, left_out)
