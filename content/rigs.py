"""Rig joint names -> H-Anim joints, for the naming families mocap files and avatars use.

One set of tables for BVH files (engine/bvh) and rigged glTF/VRM avatars (content/gltf). A
family maps a joint name to a standard H-Anim joint or to one of two roles that depend on the
body: SPINE (a torso joint between the hips and the neck) and NECK (a cervical joint); BVH
import gives them the body's joints at the nearest relative height, an avatar names its own
joints so (content/gltf/humanoid.py). Names are compared without case and without a `prefix:`
(`mixamorig:LeftArm` is `leftarm`). The family of a file is the one that knows most of its
names; "LeftShoulder" is the upper arm in Biovision files and the clavicle in Mixamo ones, and
"hand.l" is the wrist in Quaternius rigs and the hand's end in KayKit ones, so the family
matters. A name a family does not list (a twist bone, a hair bone, an end) has no H-Anim
meaning.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from snhc.content.names import STANDARD_JOINTS

SPINE = "<spine>"
NECK = "<neck>"

# {s}: l/r, {S}: Left/Right, {L}: L/R, {side}: left/right (case is ignored when names are
# compared)
_SIDES = (("l", "Left", "L", "left"), ("r", "Right", "R", "right"))
_FINGERS = (("Index", "index"), ("Middle", "middle"), ("Ring", "ring"), ("Pinky", "pinky"))


def _expand(template: dict[str, str]) -> dict[str, str]:
    """{'{s}Shldr': '{h}_shoulder'} -> lShldr/rShldr (`{s}` l/r), `{S}` Left/Right, `{L}` L/R,
    `{side}` left/right; names as written."""
    out: dict[str, str] = {}
    for name, hanim in template.items():
        if "{" not in name:
            out[name] = hanim
            continue
        for short, long, letter, word in _SIDES:
            out[name.format(s=short, S=long, L=letter, side=word)] = hanim.format(h=short)
    return out


def _sided(template: dict[str, str]) -> dict[str, str]:
    """`_expand`, the names lower-cased as they are compared."""
    return {name.lower(): hanim for name, hanim in _expand(template).items()}


def _digits(pattern: str, joint: str, first: int = 1) -> dict[str, str]:
    """Three numbered finger joints: '{S}HandIndex{k}' -> '{h}_index1..3' (k from `first`)."""
    return {pattern.replace("{k}", str(first + i)): f"{{h}}_{joint}{i + 1}" for i in range(3)}


def _fingers(pattern: str, thumb: str, first: int = 1,
             names: tuple[tuple[str, str], ...] = _FINGERS) -> dict[str, str]:
    """Thumb and four fingers, three joints each, from one pattern ({F}: the finger's name)."""
    out = _digits(pattern.replace("{F}", thumb), "thumb", first)
    for finger, hanim in names:
        out.update(_digits(pattern.replace("{F}", finger), hanim, first))
    return out


def _vrm(thumb: tuple[str, str, str]) -> dict[str, str]:
    """The VRM humanoid bone names; the thumb's three bones are named differently in 0.x and
    1.0 (0.x Proximal/Intermediate/Distal, 1.0 Metacarpal/Proximal/Distal)."""
    table = {
        "hips": "HumanoidRoot", "spine": SPINE, "chest": SPINE, "upperChest": SPINE,
        "neck": NECK, "head": "skullbase", "jaw": "temporomandibular",
        "{side}Eye": "{h}_eyeball_joint",
        "{side}Shoulder": "{h}_sternoclavicular", "{side}UpperArm": "{h}_shoulder",
        "{side}LowerArm": "{h}_elbow", "{side}Hand": "{h}_wrist", "{side}UpperLeg": "{h}_hip",
        "{side}LowerLeg": "{h}_knee", "{side}Foot": "{h}_ankle", "{side}Toes": "{h}_metatarsal",
    }
    for k, part in enumerate(thumb):
        table[f"{{side}}Thumb{part}"] = f"{{h}}_thumb{k + 1}"
    for finger, hanim in (("Index", "index"), ("Middle", "middle"), ("Ring", "ring"),
                          ("Little", "pinky")):
        for k, part in enumerate(("Proximal", "Intermediate", "Distal")):
            table[f"{{side}}{finger}{part}"] = f"{{h}}_{hanim}{k + 1}"
    return table


# VRM 1.0 bone name (as VRM writes it: leftUpperArm) -> H-Anim joint or SPINE / NECK
VRM1_HUMANOID = _expand(_vrm(("Metacarpal", "Proximal", "Distal")))
VRM1_BONES = _sided(_vrm(("Metacarpal", "Proximal", "Distal")))
VRM0_BONES = _sided(_vrm(("Proximal", "Intermediate", "Distal")))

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
    # Mixamo (names usually prefixed `mixamorig:`); Ready Player Me avatars use the same names
    # without the prefix
    "Mixamo": _sided({
        "Hips": "HumanoidRoot", "Spine": SPINE, "Spine1": SPINE, "Spine2": SPINE,
        "Spine3": SPINE, "Neck": NECK, "Head": "skullbase",
        "{S}Shoulder": "{h}_sternoclavicular", "{S}Arm": "{h}_shoulder",
        "{S}ForeArm": "{h}_elbow", "{S}Hand": "{h}_wrist", "{S}UpLeg": "{h}_hip",
        "{S}Leg": "{h}_knee", "{S}Foot": "{h}_ankle", "{S}ToeBase": "{h}_metatarsal",
        **_fingers("{S}Hand{F}{k}", "Thumb"),
    }),
    # H-Anim names, as `snhc export x.bap -o x.bvh` writes them: every joint is itself
    "H-Anim": {name.lower(): name for name in STANDARD_JOINTS},
    # the VRM humanoid bone names (VRM Animation files, VRM models' own bone maps)
    "VRM 1.0": VRM1_BONES,
    "VRM 0.x": VRM0_BONES,
    # Unreal's mannequin (and the many rigs named after it)
    "Unreal": _sided({
        "pelvis": "HumanoidRoot", **{f"spine_0{k}": SPINE for k in range(1, 6)},
        "neck_01": NECK, "head": "skullbase", "clavicle_{s}": "{h}_sternoclavicular",
        "upperarm_{s}": "{h}_shoulder", "lowerarm_{s}": "{h}_elbow", "hand_{s}": "{h}_wrist",
        "thigh_{s}": "{h}_hip", "calf_{s}": "{h}_knee", "foot_{s}": "{h}_ankle",
        "ball_{s}": "{h}_metatarsal", **_fingers("{F}_0{k}_{s}", "thumb", names=(
            ("index", "index"), ("middle", "middle"), ("ring", "ring"), ("pinky", "pinky"))),
    }),
    # Blender's human metarig and its exports (`upper_arm.L` or `upper_arm_l`)
    "Blender": _sided({
        "hips": "HumanoidRoot", "pelvis": "HumanoidRoot", "spine": SPINE,
        **{f"spine.00{k}": SPINE for k in range(1, 4)}, "chest": SPINE, "neck": NECK,
        "head": "skullbase",
        **{f"{part}{sep}{{s}}": hanim for sep in "._" for part, hanim in (
            ("shoulder", "{h}_sternoclavicular"), ("upper_arm", "{h}_shoulder"),
            ("forearm", "{h}_elbow"), ("hand", "{h}_wrist"), ("thigh", "{h}_hip"),
            ("shin", "{h}_knee"), ("foot", "{h}_ankle"), ("toe", "{h}_metatarsal"))},
    }),
    # KayKit's character rigs: `wrist.l` is the wrist, `hand.l` the hand's end (no joint)
    "KayKit": _sided({
        "hips": "HumanoidRoot", "spine": SPINE, "chest": SPINE, "neck": NECK,
        "head": "skullbase", "upperarm.{s}": "{h}_shoulder", "lowerarm.{s}": "{h}_elbow",
        "wrist.{s}": "{h}_wrist", "upperleg.{s}": "{h}_hip", "lowerleg.{s}": "{h}_knee",
        "foot.{s}": "{h}_ankle", "toes.{s}": "{h}_metatarsal",
    }),
    # Quaternius' rigs: `Hand.L` is the wrist; fingers count from 2 (Index2 is the knuckle)
    "Quaternius": _sided({
        "Hips": "HumanoidRoot", "Abdomen": SPINE, "Torso": SPINE, "Chest": SPINE,
        "Neck": NECK, "Head": "skullbase", "Shoulder.{L}": "{h}_sternoclavicular",
        "UpperArm.{L}": "{h}_shoulder", "LowerArm.{L}": "{h}_elbow", "Hand.{L}": "{h}_wrist",
        "UpperLeg.{L}": "{h}_hip", "LowerLeg.{L}": "{h}_knee", "Foot.{L}": "{h}_ankle",
        "Thumb2.{L}": "{h}_thumb1", "Thumb3.{L}": "{h}_thumb2",
        **{f"{finger}{k + 2}.{{L}}": f"{{h}}_{hanim}{k + 1}"
           for finger, hanim in _FINGERS for k in range(3)},
    }),
    # the Khronos sample CesiumMan (COLLADA2GLTF names)
    "CesiumMan": _sided({
        "Skeleton_torso_joint_1": "HumanoidRoot", "Skeleton_torso_joint_2": SPINE,
        "torso_joint_3": SPINE, "Skeleton_neck_joint_1": NECK,
        "Skeleton_neck_joint_2": "skullbase",
        # the two arms are numbered differently
        "Skeleton_arm_joint_L__4_": "l_shoulder", "Skeleton_arm_joint_L__3_": "l_elbow",
        "Skeleton_arm_joint_L__2_": "l_wrist", "Skeleton_arm_joint_R": "r_shoulder",
        "Skeleton_arm_joint_R__2_": "r_elbow", "Skeleton_arm_joint_R__3_": "r_wrist",
        "leg_joint_{L}_1": "{h}_hip",
        "leg_joint_{L}_2": "{h}_knee", "leg_joint_{L}_3": "{h}_ankle",
        "leg_joint_{L}_5": "{h}_metatarsal",
    }),
}


_PREFIXES = ("def-",)  # Blender Rigify's deforming bones: DEF-upper_arm.L


def normalise(name: str) -> str:
    """'mixamorig:LeftArm' -> 'leftarm'; 'Armature|Hips' -> 'hips' (FBX-style paths);
    'DEF-upper_arm.L' -> 'upper_arm.l'."""
    key = name.rsplit(":", 1)[-1].rsplit("|", 1)[-1].strip().lower()
    for prefix in _PREFIXES:
        if key.startswith(prefix):
            key = key[len(prefix):]
    return key


@dataclass
class NameMap:
    """What a file's joint names mean: joint index -> H-Anim joint or SPINE/NECK role."""

    family: str
    roles: dict[int, str]
    left_out: list[str] = field(default_factory=list)  # joints with no H-Anim meaning


def map_names(names: list[str], families: dict[str, dict[str, str]] | None = None) -> NameMap:
    """Pick the family (of `families`, default all) that knows most of `names` and map them;
    each target is used once (SPINE any number of times)."""
    tables = FAMILIES if families is None else families
    keys = [normalise(n) for n in names]
    scores = {fam: sum(bool(table.get(k)) for k in keys) for fam, table in tables.items()}
    family = max(scores, key=lambda fam: scores[fam])  # ties: the first listed
    table = tables[family]
    roles: dict[int, str] = {}
    taken: set[str] = set()
    left_out = []
    for index, (name, key) in enumerate(zip(names, keys, strict=True)):
        role = table.get(key)
        if not role or (role in taken and role != SPINE):  # a second neck: left out
            left_out.append(name)
            continue
        roles[index] = role
        taken.add(role)
    return NameMap(family, roles, left_out)
