"""VMC out: the axis conversion, the bone map, and `snhc stream` received by a python-osc
server on 127.0.0.1 (loopback only): the Head and LeftLowerArm rotations equal the FK's after
the documented conversion, at the clip's frame rate."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from pythonosc.dispatcher import Dispatcher
from pythonosc.osc_server import BlockingOSCUDPServer

from snhc import import_bvh, load_body, read_bap
from snhc.content.bap import write_bap
from snhc.content.errors import ConfigError
from snhc.engine.pose import ClipBinding, JointGraph, forward_kinematics, rest_pose
from snhc.engine.pose.quat import from_axis_angle, to_matrix
from snhc.engine.vmc import BoneMap, parse_target, to_unity
from snhc.tools.cli import main

MIRROR = np.diag([-1.0, 1.0, 1.0])


def unity_matrix(x: float, y: float, z: float, w: float) -> np.ndarray:
    """A received Unity quaternion as the rotation matrix it stands for (Unity's axes)."""
    return to_matrix(np.array([w, x, y, z]))


def test_turning_left_in_hanim_is_turning_left_in_unity():
    # H-Anim +90° about +Y turns the facing (+Z) to +X, the humanoid's left; in Unity the
    # avatar's left is -X, so its +Z must go to -X: a -90° turn about Unity's Y
    turn = to_matrix(from_axis_angle(np.array([0.0, 1.0, 0.0]), np.pi / 2))
    q, p = to_unity(turn, np.array([0.1, 1.5, 0.2]))
    np.testing.assert_allclose(unity_matrix(*q) @ [0, 0, 1], [-1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(p, [-0.1, 1.5, 0.2])
    # the rule the docs state: M·R·M with M = diag(-1, 1, 1)
    np.testing.assert_allclose(unity_matrix(*q), MIRROR @ turn @ MIRROR, atol=1e-12)


def test_the_rest_pose_is_sent_as_arms_down_from_the_t_pose():
    graph = JointGraph.from_body(load_body(None))
    bones = BoneMap.for_graph(graph)
    rot, _ = bones.local(graph, forward_kinematics(graph, rest_pose(graph))[0])
    q, _ = to_unity(rot, np.zeros((len(rot), 3)))
    for side, out in (("Left", -1.0), ("Right", 1.0)):  # Unity: the avatar's left is -X
        upper = unity_matrix(*q[bones.names.index(f"{side}UpperArm")])
        np.testing.assert_allclose(upper @ [out, 0, 0], [0, -1, 0], atol=1e-12)  # hangs down
        lower = unity_matrix(*q[bones.names.index(f"{side}LowerArm")])
        np.testing.assert_allclose(lower, np.eye(3), atol=1e-12)  # straight on the upper arm
    np.testing.assert_allclose(unity_matrix(*q[bones.names.index("Head")]), np.eye(3),
                               atol=1e-12)


def test_the_packet_template_gives_python_oscs_bytes(data_file):
    """`VmcSender.packet` (a template, floats written in one go) against python-osc's own
    builder, byte for byte, on the avatar and on Nancy (other bones), clip frames and times."""
    from snhc.engine.vmc import VmcSender

    sender = VmcSender("127.0.0.1", 9)
    clip = read_bap(data_file("bap/epfl_1998/applause.bap"))
    for body in (load_body(None), load_body(data_file("vrml/nancy_3name3d_v1.2b.wrl"))):
        graph = JointGraph.from_body(body)
        binding = ClipBinding(clip, graph)
        for k, t in ((0, 0.0), (31, 1.0333), (58, 12345.678)):
            world = forward_kinematics(graph, binding.frame_pose(k))[0]
            assert sender.packet(graph, world, t) == sender.bundle(graph, world, t).dgram


def test_targets():
    assert parse_target("127.0.0.1:39540") == ("127.0.0.1", 39540)
    assert parse_target("studio") == ("studio", 39539)
    for bad in ("host:abc", "host:0", "host:70000"):
        with pytest.raises(ConfigError):
            parse_target(bad)


def test_nancy_bones_stand_in_for_the_ones_she_lacks(data_file):
    body = load_body(data_file("vrml/nancy_3name3d_v1.2b.wrl"))
    assert [d.code for d in body.diagnostics] == ["hanim/segment-name"]  # returned, not warned
    bones = BoneMap.for_graph(JointGraph.from_body(body))
    names = list(bones.names)
    assert {"Hips", "Spine", "Neck", "Head", "LeftUpperArm", "RightLowerLeg"} <= set(names)
    assert "Chest" not in names and "LeftShoulder" not in names  # she has no vt*, no clavicles
    assert names[bones.parents[names.index("LeftUpperArm")]] == "Spine"  # vl1 carries her arms


@pytest.fixture
def receiver():
    """A python-osc server on 127.0.0.1 recording (arrival time, address, args), one datagram
    after the other in its own thread (a threading server may append them out of order)."""
    got: list[tuple[float, str, tuple]] = []
    dispatcher = Dispatcher()
    dispatcher.set_default_handler(lambda address, *args: got.append(
        (time.perf_counter(), address, args)))
    server = BlockingOSCUDPServer(("127.0.0.1", 0), dispatcher)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield server.server_address[1], got
    server.shutdown()
    server.server_close()


@pytest.mark.slow
def test_stream_sends_the_fk_rotations_at_the_clips_rate(data_file, receiver, capsys):
    port, got = receiver
    path = data_file("bap/epfl_1998/applause.bap")
    assert main(["stream", str(path), "--vmc", f"127.0.0.1:{port}"]) == 0
    time.sleep(0.2)  # the last datagrams
    clip = read_bap(path)
    assert f"sent {clip.num_frames} frames" in capsys.readouterr().out
    stamps = [(t, args[0]) for t, address, args in got if address == "/VMC/Ext/T"]
    assert len(stamps) == clip.num_frames
    rate = (len(stamps) - 1) / (stamps[-1][0] - stamps[0][0])
    assert abs(rate / clip.fps - 1) < 0.05, rate
    np.testing.assert_allclose([s for _, s in stamps], np.arange(clip.num_frames) / clip.fps,
                               atol=1e-6)

    graph = JointGraph.from_body(load_body(None))
    binding = ClipBinding(clip, graph)
    world = forward_kinematics(graph, binding.sample(np.arange(clip.num_frames) / clip.fps))
    # (joint, its Unity parent's joint, the T-pose -> H-Anim rest turn of both: docs)
    down = to_matrix(from_axis_angle(np.array([0.0, 0.0, 1.0]), -np.pi / 2))
    bones = {"Head": ("skullbase", "vc7", np.eye(3)),
             "LeftLowerArm": ("l_elbow", "l_shoulder", down)}
    for bone, (joint, parent, rest) in bones.items():
        received = [args[1:] for _, address, args in got
                    if address == "/VMC/Ext/Bone/Pos" and args[0] == bone]
        assert len(received) == clip.num_frames
        for k, values in enumerate(received):
            local = world[k, graph.index(parent), :3, :3].T @ world[k, graph.index(joint), :3, :3]
            ours = rest.T @ local @ rest
            np.testing.assert_allclose(unity_matrix(*values[3:]), MIRROR @ ours @ MIRROR,
                                       atol=1e-4)
    moving = np.array([args[4:] for _, a, args in got
                       if a == "/VMC/Ext/Bone/Pos" and args[0] == "LeftLowerArm"])
    assert np.ptp(moving, axis=0).max() > 0.5  # the clap: the forearm really turns


@pytest.mark.slow
@pytest.mark.window
def test_play_sends_each_drawn_frame(data_file, receiver, tmp_path):
    """`snhc play --vmc` of imported mocap in a real window under Xvfb (its own process: never
    EGL and GLX in one): the clip plays, and the engine's VMC system sends the drawn poses."""
    if shutil.which("xvfb-run") is None:
        pytest.skip("needs xvfb-run (apt-get install -y xvfb xauth)")
    port, got = receiver
    walk = tmp_path / "walk.bap"
    write_bap(import_bvh(data_file("bvh/cmu_walk.bvh"), fps=30), walk)
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 800x600x24", sys.executable, "-m",
           "snhc.tools.cli", "play", str(walk), "--vmc", f"127.0.0.1:{port}", "--quit-after",
           "3", "-q"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120,
                          env={**os.environ, "OMP_NUM_THREADS": "1"}, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    time.sleep(0.2)
    arms = [args for _, address, args in got
            if address == "/VMC/Ext/Bone/Pos" and args[0] == "LeftLowerArm"]
    assert len(arms) > 20  # a few seconds of drawn frames
    assert len({tuple(a[4:]) for a in arms}) > 5  # the forearm swings with the walk
    hips = [args[1:4] for _, address, args in got
            if address == "/VMC/Ext/Bone/Pos" and args[0] == "Hips"]
    assert hips[-1][2] - hips[0][2] > 0.5  # and the walker goes forward (Unity +Z)


@pytest.mark.slow
@pytest.mark.window
def test_the_tracked_head_drives_the_receiver(data_file, receiver, tmp_path):
    """`snhc track VIDEO --play --vmc`: the live tracker's head BAPs reach the receiver as the
    Head bone's rotation (Wallflower: 15 empty frames, then John walks in and sits)."""
    cv2 = pytest.importorskip("cv2")
    if shutil.which("xvfb-run") is None:
        pytest.skip("needs xvfb-run (apt-get install -y xvfb xauth)")
    port, got = receiver
    cap = cv2.VideoCapture(str(data_file("video/wallflower/MovedObject_b00000-b00900_ffv1.avi")))
    for _ in range(622):
        cap.grab()
    clip = tmp_path / "clip.avi"
    out = cv2.VideoWriter(str(clip), cv2.VideoWriter_fourcc(*"FFV1"), 15, (160, 120))
    for _ in range(622, 760):
        out.write(cap.read()[1])
    out.release()
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 800x600x24", sys.executable, "-m",
           "snhc.tools.cli", "track", str(clip), "--play", "--reference-frames", "15",
           "--out", str(tmp_path / "live.bap"), "--vmc", f"127.0.0.1:{port}",
           "--quit-after", "20", "-q"]  # the tracker's process starts in a few s
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=tmp_path,
                          env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stdout + done.stderr
    time.sleep(0.2)
    heads = [args[4:] for _, address, args in got
             if address == "/VMC/Ext/Bone/Pos" and args[0] == "Head"]
    assert len(heads) > 20
    assert min(abs(q[3]) for q in heads) < 1.0 - 1e-6  # the head turned at some frame


@pytest.mark.slow
def test_track_streams_vmc_at_the_cameras_rate_without_a_window(data_file, receiver, tmp_path,
                                                                 capsys, monkeypatch):
    """`snhc track VIDEO --vmc` (no --play, no display): headless, each tracked head pose out
    as it is measured, the idle's body between them; the stream ends with the video."""
    cv2 = pytest.importorskip("cv2")
    monkeypatch.delenv("DISPLAY", raising=False)
    port, got = receiver
    cap = cv2.VideoCapture(str(data_file("video/headtrackr/capture4.mp4")))
    clip = tmp_path / "clip.avi"
    out = cv2.VideoWriter(str(clip), cv2.VideoWriter_fourcc(*"MJPG"), 20, (320, 240))
    for _ in range(60):  # three seconds at 20 fps, a face in view
        out.write(cap.read()[1])
    out.release()
    assert main(["track", str(clip), "--vmc", f"127.0.0.1:{port}"]) == 0
    printed = capsys.readouterr().out
    assert "no window; Ctrl-C stops" in printed
    said = re.search(r"quit: the input ended; (\d+) head poses tracked, (\d+) VMC frames sent",
                     printed)
    assert said, printed
    poses, sent = int(said[1]), int(said[2])
    assert poses > 20 and sent >= poses
    time.sleep(0.2)
    heads = [args[4:] for _, address, args in got
             if address == "/VMC/Ext/Bone/Pos" and args[0] == "Head"]
    assert len(heads) == sent  # one Head bone a packet: every packet arrived
    hips = [args[1] for _, address, args in got
            if address == "/VMC/Ext/Bone/Pos" and args[0] == "Hips"]
    assert max(hips) - min(hips) > 0.001  # the idle shifts the weight under the head (m)
