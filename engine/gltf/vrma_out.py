"""VRM Animation out: a clip on a body as a `.vrma` file (the VRMC_vrm_animation 1.0 glTF
extension), so that VRM apps (three-vrm, UniVRM, VSeeFace, ...) play MPEG-4 clips.

    export_vrma(read_bap("applause.bap"), body, "applause.vrma")

The file holds a humanoid skeleton, one node per VRM bone, in the VRM T-pose with every rest
rotation the identity (so each rotation is VRM's "normalized" local rotation, the form any VRM
model retargets from), the `humanBones` map, and one animation: a rotation channel for every
bone and the hips' translation, at the clip's frame times, LINEAR. See docs/avatars.md.

The body's H-Anim joints become VRM bones by name (`content.rigs.VRM1_HUMANOID`); the torso:
`spine` the lowest torso joint, `upperChest` the one the arms hang from, `chest` the one half
way between (each only if distinct), `neck` the lowest neck joint. The T-pose is the body's
rest pose with the arms swung out along +-X and the legs straight down (`content.gltf.repose`);
a bone's world rotation is then Q = R(W_j) * R(K_j)^T (W_j the joint's FK world transform, K_j
its T-pose swing), and its local rotation Q_parent^T * Q.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from snhc.content.bap import UNIT_SI, BapClip
from snhc.content.errors import OutputError, SnhcError
from snhc.content.gltf.repose import repose
from snhc.content.model import Body
from snhc.content.rigs import NECK, SPINE, VRM1_HUMANOID
from snhc.engine.gltf.animation import CHUNK, Channels, continuous
from snhc.engine.gltf.buffer import BufferBuilder, write_gltf
from snhc.engine.gltf.export import asset
from snhc.engine.pose import JointGraph, forward_kinematics, pose_from_values, quat
from snhc.engine.pose.skeleton import CHAINS

EXTENSION = "VRMC_vrm_animation"
TORSO = CHAINS["spine"][0][:-8]  # vl5 ... vt1
CERVICAL = CHAINS["spine"][0][-8:-1]  # vc7 ... vc1
REQUIRED = ("hips", "spine", "head", "leftUpperArm", "leftLowerArm", "leftHand",
            "rightUpperArm", "rightLowerArm", "rightHand", "leftUpperLeg", "leftLowerLeg",
            "leftFoot", "rightUpperLeg", "rightLowerLeg", "rightFoot")
# the VRM T-pose: arms along +-X (the humanoid's left is +X), legs straight down
T_POSE = {
    **{f"l_{j}": np.array([1.0, 0.0, 0.0]) for j in ("shoulder", "elbow", "wrist")},
    **{f"r_{j}": np.array([-1.0, 0.0, 0.0]) for j in ("shoulder", "elbow", "wrist")},
    **{f"{s}_{j}": np.array([0.0, -1.0, 0.0]) for s in "lr" for j in ("hip", "knee")},
}


def vrm_bones(body: Body) -> dict[str, int]:
    """VRM bone name -> body joint index, hips first and every parent before its children."""
    index = {j.name: i for i, j in enumerate(body.joints)}
    bones = {bone: index[hanim] for bone, hanim in VRM1_HUMANOID.items()
             if hanim not in (SPINE, NECK) and hanim in index}
    torso = [index[n] for n in TORSO if n in index]
    if torso:
        bones["spine"] = torso[0]
        arm = next((index[n] for n in ("l_sternoclavicular", "l_acromioclavicular",
                                       "l_shoulder") if n in index), None)
        holder = _nearest(body, arm, set(torso)) if arm is not None else None
        if holder is not None and holder != torso[0]:
            bones["upperChest"] = holder
            middle = torso[torso.index(holder) // 2] if holder in torso else None
            if middle is not None and middle not in (torso[0], holder):
                bones["chest"] = middle
    neck = next((index[n] for n in CERVICAL if n in index), None)
    if neck is not None:
        bones["neck"] = neck
    lacking = [b for b in REQUIRED if b not in bones]
    if lacking:
        raise SnhcError(f"{body.name or 'the body'}: no joint for the VRM bones "
                        f"{', '.join(lacking)}: a VRM Animation needs a whole humanoid")
    depth = {b: _depth(body, j) for b, j in bones.items()}
    return dict(sorted(bones.items(), key=lambda item: (depth[item[0]], item[1])))


def _nearest(body: Body, joint: int, among: set[int]) -> int | None:
    """The nearest ancestor of `joint` in `among`."""
    j = body.joints[joint].parent
    while j >= 0 and j not in among:
        j = body.joints[j].parent
    return j if j >= 0 else None


def _depth(body: Body, joint: int) -> int:
    depth = 0
    while body.joints[joint].parent >= 0:
        joint = body.joints[joint].parent
        depth += 1
    return depth


def export_vrma(clip: BapClip, body: Body, out: str | Path,
                progress: Callable[[int], None] | None = None) -> Path:
    """Write the clip on the body as OUT.vrma (module docstring; another suffix is refused
    before the work). Returns the path."""
    if Path(out).suffix.lower() != ".vrma":
        raise OutputError(f"{out}: a VRM Animation file ends with .vrma (glTF is export_gltf's)")
    if clip.num_frames == 0 or not clip.fps > 0:
        raise SnhcError(f"{clip.source or clip.name or 'clip'}: no frames at a positive rate to "
                        "write")
    bones = vrm_bones(body)
    joints = list(bones.values())
    owners = set(joints)
    parents = {b: _nearest(body, j, owners) for b, j in bones.items()}
    rest = repose([j.name for j in body.joints], body.parents, body.centers, {}, T_POSE).world
    centres = np.einsum("jab,jb->ja", rest[:, :3, :3], body.centers) + rest[:, :3, 3]
    ground = _ground(body, centres)
    centres[:, 1] -= ground
    scale = float(body.metres_per_unit)
    names = list(bones)
    nodes: list[dict[str, Any]] = []
    for bone, j in bones.items():
        p = parents[bone]
        offset = centres[j] - (centres[p] if p is not None else 0.0)
        node: dict[str, Any] = {"name": bone, "translation": [float(v) for v in offset * scale]}
        children = [names.index(c) for c, q in parents.items() if q == j]
        if children:
            node["children"] = children
        nodes.append(node)
    buffer = BufferBuilder()
    rotations, hips = _tracks(clip, body, bones, parents, rest, progress)
    hips[:, 1] -= ground
    channels = Channels(buffer, clip)
    channels.add(0, "translation", hips * scale)
    for k in range(len(names)):
        channels.add_rotation(k, rotations[:, k])
    document: dict[str, Any] = {
        "asset": asset(body), "extensionsUsed": [EXTENSION],
        "extensions": {EXTENSION: {"specVersion": "1.0", "humanoid": {
            "humanBones": {bone: {"node": k} for k, bone in enumerate(names)}}}},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": nodes,
        "animations": [channels.animation(clip.name or "clip")],
    }
    (path,) = write_gltf(document, buffer, Path(out))
    return path


def _ground(body: Body, t_pose: np.ndarray) -> float:
    """The height that goes to VRM's y = 0: the body's floor (its lowest point), moved as far
    as straightening the legs into the T-pose moves the ankles (H-Anim's rest knees bend)."""
    lows = [float(s.positions[:, 1].min()) for s in body.segments if len(s.positions)]
    floor = min(lows) if lows else float(body.centers[:, 1].min())
    ankles = [i for i, j in enumerate(body.joints) if j.name in ("l_ankle", "r_ankle")]
    if not ankles:
        return floor
    return floor + float(t_pose[ankles, 1].min() - body.centers[ankles, 1].min())


def _tracks(clip: BapClip, body: Body, bones: dict[str, int], parents: dict[str, int | None],
            rest: np.ndarray, progress: Callable[[int], None] | None
            ) -> tuple[np.ndarray, np.ndarray]:
    """(F, B, 4) local bone rotations (w, x, y, z, signs continuous) and (F, 3) hips places."""
    graph = JointGraph.from_body(body)
    joints = np.array(list(bones.values()))
    undo = rest[joints, :3, :3].transpose(0, 2, 1)  # R(K_j)^T
    columns = [list(bones).index(_bone(bones, p)) if p is not None else -1
               for p in parents.values()]
    root = bones["hips"]
    blocks, places = [], []
    for start in range(0, clip.num_frames, CHUNK):
        pose = pose_from_values(graph, clip.values[start:start + CHUNK] * UNIT_SI)
        world = forward_kinematics(graph, pose)
        q_world = world[:, joints, :3, :3] @ undo  # (n, B, 3, 3)
        parent = np.stack([q_world[:, c] if c >= 0 else np.broadcast_to(np.eye(3),
                                                                        q_world[:, 0].shape)
                           for c in columns], axis=1)
        local = parent.transpose(0, 1, 3, 2) @ q_world
        blocks.append(quat.from_matrix(local))
        places.append(world[:, root, :3, :3] @ graph.centers[root] + world[:, root, :3, 3])
        if progress is not None:
            progress(len(pose.translation))
    return continuous(np.concatenate(blocks)), np.concatenate(places)


def _bone(bones: dict[str, int], joint: int) -> str:
    return next(b for b, j in bones.items() if j == joint)
