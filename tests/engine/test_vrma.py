"""VRM Animation out and in: the shared .vrma files read and retarget onto a body; a clip
written as .vrma passes the Khronos validator with no error or warning, rests in the VRM T-pose
and reads back to the same limb directions; `snhc export` takes both directions."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest
from test_gltf import validate

import snhc
from snhc.engine.gltf.vrma_in import read_vrma
from snhc.engine.gltf.vrma_out import REQUIRED
from snhc.tools.cli import main

BONES = [(f"{s}_{a}", f"{s}_{b}") for s in "lr"
         for a, b in (("shoulder", "elbow"), ("elbow", "wrist"), ("hip", "knee"),
                      ("knee", "ankle"))]


def directions(body, clip) -> np.ndarray:
    xyz = snhc.joint_positions(clip, body)
    names = [j.name for j in body.joints]
    d = np.stack([xyz[:, names.index(b)] - xyz[:, names.index(a)] for a, b in BONES], axis=1)
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def document(path) -> dict:
    raw = path.read_bytes()
    size, _ = struct.unpack("<II", raw[12:20])
    return json.loads(raw[20:20 + size])


@pytest.fixture(scope="module")
def avatar():
    return snhc.load_body(None)


@pytest.mark.parametrize("name, bones, frames, fps", [("test.vrma", 51, 91, 30.0),
                                                       ("idle_loop.vrma", 22, 250, 24.0)])
def test_the_shared_files_read(data_file, name, bones, frames, fps):
    motion = read_vrma(data_file(f"avatars/vrma/{name}"))
    assert (len(motion.joints), motion.num_frames, motion.fps) == (bones, frames, fps)
    assert motion.names[0] == "hips"


def test_they_retarget_onto_a_body(data_file, avatar):
    names = [j.name for j in avatar.joints]
    wrist, shoulder = names.index("l_wrist"), names.index("l_shoulder")
    t_pose = snhc.joint_positions(snhc.import_vrma(data_file("avatars/vrma/test.vrma"), avatar),
                                  avatar)
    arm = t_pose[0, wrist] - t_pose[0, shoulder]  # test.vrma rests in the T-pose
    assert arm[0] > 0.5 and abs(arm[1]) < 0.05
    idle = snhc.import_vrma(data_file("avatars/vrma/idle_loop.vrma"), avatar)
    note = idle.diagnostics[-1]
    assert note.code == "vrma/mapping" and note.severity == "note"
    assert "VRM 1.0 names: 22 joints mapped" in note.message
    xyz = snhc.joint_positions(idle, avatar)
    assert (xyz[:, wrist, 1] < xyz[:, shoulder, 1] - 0.4).all()  # arms down, idling
    assert np.ptp(xyz[:, names.index("skullbase")], axis=0).max() > 0.005  # it moves


@pytest.fixture(scope="module")
def written(tmp_path_factory, shared_data, avatar):
    out = tmp_path_factory.mktemp("vrma")
    clip = snhc.read_bap(shared_data / "bap" / "epfl_1998" / "applause.bap")
    michelle = snhc.load_body(shared_data / "avatars" / "Michelle.glb")
    return {"avatar": (snhc.export_vrma(clip, avatar, out / "avatar.vrma"), avatar, clip),
            "michelle": (snhc.export_vrma(clip, michelle, out / "michelle.vrma"), michelle, clip)}


def test_a_written_file_passes_the_validator(written):
    paths = [path for path, _, _ in written.values()]
    for path, report in zip(paths, validate(paths), strict=True):
        assert (report["numErrors"], report["numWarnings"]) == (0, 0), (path.name, report)


def test_a_written_file_is_a_vrm_t_pose_humanoid(written):
    doc = document(written["avatar"][0])
    ext = doc["extensions"]["VRMC_vrm_animation"]
    assert ext["specVersion"] == "1.0" and set(REQUIRED) <= set(ext["humanoid"]["humanBones"])
    nodes = doc["nodes"]
    assert not any("rotation" in n or "scale" in n for n in nodes)  # rest rotations: identity
    bone = {b: nodes[v["node"]] for b, v in ext["humanoid"]["humanBones"].items()}
    lower, hand = bone["leftLowerArm"]["translation"], bone["leftHand"]["translation"]
    assert lower[0] > 0.25 and hand[0] > 0.2 and abs(hand[1]) < 1e-6  # along +X
    assert bone["rightHand"]["translation"][0] < -0.2
    shin = bone["leftFoot"]["translation"]
    assert shin[1] < -0.35 and abs(shin[0]) < 1e-6 and abs(shin[2]) < 1e-6  # straight down
    channels = doc["animations"][0]["channels"]
    assert len(channels) == len(nodes) + 1  # a rotation per bone and the hips' translation


@pytest.mark.parametrize("name", ["avatar", "michelle"])
def test_a_written_file_reads_back_to_the_same_limb_directions(written, name):
    path, body, clip = written[name]
    back = snhc.import_vrma(path, body)
    assert back.num_frames == clip.num_frames and back.fps == clip.fps
    off = np.degrees(np.arccos(np.clip(np.sum(directions(body, back) * directions(body, clip),
                                              axis=-1), -1, 1)))
    assert off.max() < 0.5
    drift = snhc.joint_positions(back, body)[:, 0] - snhc.joint_positions(clip, body)[:, 0]
    assert np.abs(drift).max() < 0.005  # the hips, within 5 mm


def test_snhc_export_writes_and_reads_vrma(tmp_path, data_file, capsys):
    applause = str(data_file("bap/epfl_1998/applause.bap"))
    vrma, bap = tmp_path / "clap.vrma", tmp_path / "clap.bap"
    assert main(["export", applause, "-o", str(vrma)]) == 0
    assert "VRM Animation, T-pose, metres" in capsys.readouterr().out
    assert main(["export", str(vrma), "-o", str(bap)]) == 0
    out = capsys.readouterr().out
    assert "VRM 1.0 names:" in out and f"wrote {bap} (59 frames at 30 fps" in out
    assert snhc.read_bap(bap).num_frames == 59


def test_another_suffix_is_refused_before_the_work(tmp_path, data_file):
    with pytest.raises(snhc.OutputError, match="ends with .vrma"):
        snhc.export_vrma(data_file("bap/epfl_1998/applause.bap"), None, tmp_path / "x.glb")
    assert not list(tmp_path.iterdir())
