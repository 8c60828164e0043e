"""The same motion written another way imports to the same BAPs: other joint names (Mixamo,
Biovision), other units, other channel orders, the root's channels reordered, the file facing
the other way. And `.bap -> .bvh -> .bap` through snhc's own writer gives the BAPs back."""

from __future__ import annotations

import numpy as np
import pytest

from snhc import load_body, read_bap
from snhc.content.bap import BAPS
from snhc.engine.bvh import import_bvh
from snhc.engine.bvh.reader import Bvh, parse_bvh, read_bvh
from snhc.engine.bvh.retarget import retarget
from snhc.engine.bvh.rotations import euler
from snhc.engine.bvh.writer import write_bvh
from snhc.engine.pose import ClipBinding, JointGraph

ORDERS = ("xyz", "yzx", "zyx", "xzy", "yxz", "zxy")
KARATE_AS_MIXAMO = {
    "Hips": "mixamorig:Hips", "Chest": "mixamorig:Spine", "Chest2": "mixamorig:Spine1",
    "Neck": "mixamorig:Neck", "Head": "mixamorig:Head",
    **{f"{S}{a}": f"mixamorig:{S}{b}" for S in ("Left", "Right") for a, b in (
        ("Collar", "Shoulder"), ("Shoulder", "Arm"), ("Elbow", "ForeArm"), ("Wrist", "Hand"),
        ("Hip", "UpLeg"), ("Knee", "Leg"), ("Ankle", "Foot"))},
}
WALK_AS_BIOVISION = {
    "hip": "Hips", "abdomen": "Spine", "chest": "Chest", "neck": "Neck", "head": "Head",
    **{f"{s}{a}": f"{S}{b}" for s, S in (("l", "Left"), ("r", "Right")) for a, b in (
        ("Collar", "Collar"), ("Shldr", "Shoulder"), ("ForeArm", "Elbow"), ("Hand", "Wrist"),
        ("Thigh", "Hip"), ("Shin", "Knee"), ("Foot", "Ankle"))},
}


def rewrite(bvh: Bvh, names: dict[str, str], scale: float, turn: np.ndarray) -> str:
    """The motion as BVH text with new names, offsets x scale, the whole file turned by `turn`
    (a rotation), each joint's rotation channels in another order and the root's rotation
    channels before its position ones."""
    local = turn @ bvh.local_rotations() @ turn.T
    root_path = bvh.local_translations()[:, 0] @ turn.T * scale
    lines, columns = ["HIERARCHY"], []

    def joint(b: int, depth: int) -> None:
        pad, j = "  " * depth, bvh.joints[b]
        order = ORDERS[b % len(ORDERS)]
        rotations = [f"{a.upper()}rotation" for a in order]
        channels = rotations + (["Xposition", "Yposition", "Zposition"] if b == 0 else [])
        keyword = "ROOT" if b == 0 else "JOINT"
        lines.extend([f"{pad}{keyword} {names.get(j.name, j.name)}", f"{pad}{{",
                      f"{pad}  OFFSET {' '.join(map(str, turn @ j.offset * scale))}",
                      f"{pad}  CHANNELS {len(channels)} {' '.join(channels)}"])
        columns.append(np.degrees(euler(local[:, b], order)))
        if b == 0:
            columns.append(root_path)
        for child in (c for c, k in enumerate(bvh.joints) if k.parent == b):
            joint(child, depth + 1)
        if j.end is not None:
            lines.extend([f"{pad}  End Site", f"{pad}  {{",
                          f"{pad}    OFFSET {' '.join(map(str, turn @ j.end * scale))}",
                          f"{pad}  }}"])
        lines.append(f"{pad}}}")

    joint(0, 0)
    motion = np.concatenate(columns, axis=1)
    lines += ["MOTION", f"Frames: {bvh.num_frames}", f"Frame Time: {bvh.frame_time}"]
    lines += [" ".join(f"{v:.12g}" for v in row) for row in motion]
    return "\n".join(lines) + "\n"


HALF_TURN = np.diag([-1.0, 1.0, -1.0])  # facing -Z instead of +Z
TRANSLATIONS = [180, 181, 182]  # BAPs 181-183, 0-based
ROTATIONS = [b.number - 1 for b in BAPS[:186] if b.kind == "rotation"]


@pytest.mark.slow
@pytest.mark.parametrize(("file", "names", "family", "scale", "turn"), [
    ("karate", KARATE_AS_MIXAMO, "Mixamo", 0.0254, np.eye(3)),  # inches -> metres
    ("cmu_walk", WALK_AS_BIOVISION, "Biovision", 10.0, HALF_TURN),  # cm -> mm, turned round
])
def test_another_spelling_of_the_motion_imports_to_the_same_baps(shared_data, file, names,
                                                                 family, scale, turn):
    original = read_bvh(shared_data / "bvh" / f"{file}.bvh")
    variant = parse_bvh(rewrite(original, names, scale, turn), "variant.bvh")
    assert [j.rotation_order() for j in variant.joints[:3]] == ["xyz", "yzx", "zyx"]
    body = load_body(None)
    ours, theirs = retarget(original, body), retarget(variant, body)
    assert theirs.family == family
    assert list(theirs.mapped.values()) == list(ours.mapped.values())
    diff = np.abs(theirs.clip.values - ours.clip.values)
    assert diff[:, ROTATIONS].max() <= 2  # 2e-5 rad (rounding of the decimal text)
    assert diff[:, TRANSLATIONS].max() <= 1  # mm


@pytest.mark.slow
@pytest.mark.parametrize("model", [None, "vrml/nancy_3name3d_v1.2b.wrl"])
@pytest.mark.parametrize("name", ["applause", "sad", "bof"])
def test_bap_to_bvh_to_bap_gives_the_baps_back(data_file, tmp_path, model, name):
    body = load_body(data_file(model) if model else None)
    clip = read_bap(data_file(f"bap/epfl_1998/{name}.bap"))
    write_bvh(clip, body, tmp_path / "clip.bvh")
    back = import_bvh(tmp_path / "clip.bvh", body)
    graph = JointGraph.from_body(body)
    assert back.num_frames == clip.num_frames and back.fps == clip.fps
    # a joint that also carries BAPs of joints the body lacks (Nancy's clavicles, folded into
    # her shoulders) comes back as its own BAPs alone: the same rotation, other values
    carriers = {graph.folded[n] for n in clip.moving() if n in graph.folded}
    own = [b.number - 1 for b in BAPS[:186] if b.joint in graph.names
           and b.joint not in carriers and b.number not in graph.folded]
    diff = np.abs(back.values - clip.values)
    rotations = sorted(set(own) & set(ROTATIONS))
    assert np.degrees(diff[:, rotations].max() * 1e-5) < 0.01
    assert diff[:, TRANSLATIONS].max() <= 1  # mm
    ours, theirs = ClipBinding(back, graph), ClipBinding(clip, graph)
    dots = np.abs(np.sum(ours.rotations * theirs.rotations, axis=-1))
    assert 1.0 - dots.min() < 1e-9  # every joint's local rotation, carriers included
