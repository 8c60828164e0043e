"""An avatar everywhere a body is taken, through the real commands: `snhc render`, `snhc stream
--vmc`, `snhc play` (a real window under Xvfb), `snhc track --play` (the tracked head live on
an avatar) and `snhc convert`'s pointer to --body."""

from __future__ import annotations

import re
import time

import numpy as np
import pytest
from test_play_window import need_tools, play_under_xvfb
from test_track_cli import WALLFLOWER, _cut, _track_under_xvfb

import snhc
from snhc.content.bap import read_bap
from snhc.tools.cli import main

GODETTE = "avatars/Godette_vrm_v4.vrm"


def test_render_draws_a_textured_vrm(tmp_path, data_file, capsys, ctx):
    from PIL import Image

    applause = str(data_file("bap/epfl_1998/applause.bap"))
    out = tmp_path / "frames"
    assert main(["render", applause, "--body", str(data_file(GODETTE)), "-o", f"{out}/",
                 "--frames", "38:40", "--size", "240x320", "-q"]) == 0
    shots = sorted(out.glob("*.png"))
    assert [p.name for p in shots] == ["frame_00038.png", "frame_00039.png"]
    rgb = np.asarray(Image.open(shots[0]).convert("RGB")).astype(int)
    blue_hair = (rgb[..., 2] > rgb[..., 0] + 60) & (rgb[..., 2] > 150)  # her texture's blue
    assert blue_hair[: rgb.shape[0] // 3].sum() > 200


@pytest.mark.slow
def test_stream_sends_a_vrma_on_an_avatar_to_vmc(data_file, receiver, capsys):
    port, got = receiver
    motion = str(data_file("avatars/vrma/test.vrma"))  # 3 s, streamed in real time
    casual = str(data_file("avatars/Casual.glb"))
    assert main(["stream", motion, "--vmc", f"127.0.0.1:{port}", "--body", casual]) == 0
    time.sleep(0.2)
    out = capsys.readouterr().out
    mapped = re.search(r"VRM 1.0 names: (\d+) joints mapped", out)
    assert mapped and int(mapped.group(1)) > 30 and "91 frames at 30 fps" in out
    bones = {args[0] for address, args in got if address == "/VMC/Ext/Bone/Pos"}
    assert {"Hips", "Spine", "Head", "LeftUpperArm", "RightLowerLeg", "LeftHand"} <= bones


def test_convert_points_an_avatar_to_body(data_file, tmp_path, capsys):
    assert main(["convert", str(data_file(GODETTE)), "-o", str(tmp_path / "pack")]) == 1
    err = capsys.readouterr().err.strip()
    assert "is a glTF/VRM avatar: use it as it is, with --body" in err
    assert len(err.splitlines()) == 1 and not (tmp_path / "pack").exists()


@pytest.mark.slow
@pytest.mark.window
def test_play_shows_an_avatar_in_a_real_window(tmp_path, data_file):
    from PIL import Image

    need_tools()
    applause = data_file("bap/epfl_1998/applause.bap")
    done, shot = play_under_xvfb(tmp_path, "Escape", str(applause), "--body",
                                 str(data_file("avatars/Michelle.glb")), "--size", "320x400")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "quit: escape" in done.stdout
    rgb = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    yellow = (rgb[..., 0] > rgb[..., 2] + 60) & (rgb[..., 1] > rgb[..., 2] + 40)  # her trousers
    assert yellow.sum() > 1000


@pytest.mark.window
@pytest.mark.slow
def test_track_play_drives_an_avatars_head(data_file, tmp_path):
    """The tracked head live on a VRM avatar; the head BAPs it wrote turn the avatar's head as
    they turn the built-in avatar's (the same world rotation of the skull base)."""
    clip = _cut(data_file(WALLFLOWER), 622, 720 - 622, tmp_path / "clip.avi")
    bap, shot = tmp_path / "live.bap", tmp_path / "shot.png"
    done = _track_under_xvfb(str(clip), "--play", "--body", str(data_file(GODETTE)),
                             "--reference-frames", "15", "--out", str(bap), "--screenshot",
                             str(shot), "--quit-after", "10")
    assert done.returncode == 0, done.stdout + done.stderr
    assert shot.is_file()
    tracked = read_bap(bap, lenient=True)
    assert tracked.num_frames > 10
    from snhc.engine.pose import ClipBinding, JointGraph, forward_kinematics

    heads = []
    for body in (snhc.load_body(data_file(GODETTE)), snhc.load_body(None)):
        graph = JointGraph.from_body(body)
        binding = ClipBinding(tracked, graph)
        world = forward_kinematics(graph, binding.sample(np.arange(tracked.num_frames)
                                                         / tracked.fps))
        heads.append(world[:, graph.index("skullbase"), :3, :3])
    turned = np.degrees(np.arccos(np.clip((np.trace(heads[0] @ heads[1].transpose(0, 2, 1),
                                                    axis1=1, axis2=2) - 1) / 2, -1, 1)))
    assert turned.max() < 0.01
