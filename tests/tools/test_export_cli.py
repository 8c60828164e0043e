"""`snhc export`: real .bap files to .glb, .gltf and .bvh on real bodies; the .bvh -> .bap
dispatch; bad input gives one line and exit status 1, never a traceback."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest

import snhc
import snhc.engine.bvh
from snhc.content.bap import write_bap
from snhc.content.load import load_body
from snhc.tools.cli import main


@pytest.fixture
def applause(data_file):
    return str(data_file("bap/epfl_1998/applause.bap"))


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    return err


def test_bap_to_glb_on_nancy(tmp_path, applause, data_file, capsys):
    out = tmp_path / "clap.glb"
    nancy = str(data_file("vrml/nancy_3name3d_v1.2b.wrl"))
    assert main(["export", applause, "--body", nancy, "-o", str(out)]) == 0
    assert f"wrote {out} (59 frames at 30 fps on Nancy V1.2b, 17 joints" in capsys.readouterr().out
    magic, version, length = struct.unpack("<4sII", out.read_bytes()[:12])
    assert (magic, version, length) == (b"glTF", 2, out.stat().st_size)
    size, _ = struct.unpack("<II", out.read_bytes()[12:20])
    doc = json.loads(out.read_bytes()[20:20 + size])
    body = load_body(nancy)
    assert [n["name"] for n in doc["nodes"][:17]] == [j.name for j in body.joints]


def test_bap_to_glb_on_an_avatar_keeps_its_texture(tmp_path, applause, data_file, capsys):
    out = tmp_path / "manny.glb"
    avatar = str(data_file("avatars/kaykit_manny/manny_med_mod.gltf"))
    assert main(["export", applause, "--body", avatar, "-o", str(out)]) == 0
    assert "59 frames at 30 fps on manny_med_mod, 20 joints" in capsys.readouterr().out
    size, _ = struct.unpack("<II", out.read_bytes()[12:20])
    doc = json.loads(out.read_bytes()[20:20 + size])
    assert doc["images"][0]["mimeType"] == "image/png"
    assert doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] == {"index": 0}


def test_bap_to_gltf_writes_the_bin_beside_it(tmp_path, applause, capsys):
    out = tmp_path / "sub" / "clap.gltf"
    assert main(["export", applause, "-o", str(out)]) == 0
    assert f"wrote {out}, {out.with_suffix('.bin')} (" in capsys.readouterr().out
    doc = json.loads(out.read_text())
    assert doc["buffers"][0]["uri"] == "clap.bin"
    assert doc["buffers"][0]["byteLength"] == out.with_suffix(".bin").stat().st_size


def test_bap_to_bvh_on_the_avatar(tmp_path, applause, capsys):
    out = tmp_path / "clap.bvh"
    assert main(["export", applause, "-o", str(out)]) == 0
    assert "89 joints; BVH, metres and degrees" in capsys.readouterr().out
    text = out.read_text()
    assert text.startswith("HIERARCHY\nROOT HumanoidRoot\n")
    assert "Frames: 59\nFrame Time: 0.03333333\n" in text


@pytest.mark.slow
def test_a_long_clip_shows_progress(tmp_path, applause, capsys):
    from dataclasses import replace

    clip = snhc.read_bap(applause)
    repeat = 40  # 2360 frames: past LONG_CLIP
    long = replace(clip, values=np.tile(clip.values, (repeat, 1)),
                   masks=np.tile(clip.masks, (repeat, 1)),
                   frame_numbers=np.arange(clip.num_frames * repeat))
    source = write_bap(long, tmp_path / "long.bap")
    assert main(["export", str(source), "-o", str(tmp_path / "long.bvh")]) == 0
    assert "writing: 2360/2360 frames" in capsys.readouterr().err
    assert main(["export", str(source), "-o", str(tmp_path / "long.glb")]) == 0
    assert "posing: 2360/2360 frames" in capsys.readouterr().err


def test_reading_options_reach_the_reader(tmp_path, data_file, capsys):
    sit = str(data_file("bap/vreng_2020/sit.bap"))
    out = tmp_path / "sit.bvh"
    assert main(["export", sit, "--unit", "vreng", "--layout", "vreng-old", "-o", str(out)]) == 0
    clip = snhc.read_bap(sit, unit="vreng", layout="vreng-old")
    assert f"Frames: {clip.num_frames}\n" in out.read_text()


def test_bvh_to_bap_goes_through_import_bvh(tmp_path, applause, monkeypatch, capsys):
    clip = snhc.read_bap(applause)
    calls = []

    def fake_import(path, body, fps=None):
        calls.append((path, body.name, fps))
        return clip

    monkeypatch.setattr(snhc.engine.bvh, "import_bvh", fake_import, raising=False)
    motion = tmp_path / "walk.bvh"
    motion.write_text("HIERARCHY\n")
    out = tmp_path / "walk.bap"
    assert main(["export", str(motion), "-o", str(out), "--fps", "25"]) == 0
    assert calls == [(motion, "snhc default avatar", 25.0)]
    assert np.array_equal(snhc.read_bap(out).values, clip.values)


def test_real_bvh_to_bap(tmp_path, data_file, capsys):
    out = tmp_path / "walk.bap"
    assert main(["export", str(data_file("bvh/cmu_walk.bvh")), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "joints mapped" in printed and f"wrote {out} (" in printed
    clip = snhc.read_bap(out)
    assert clip.fps == 120 and clip.num_frames > 100


def test_a_truncated_bvh_is_one_line(tmp_path, capsys):
    motion = tmp_path / "walk.bvh"
    motion.write_text("HIERARCHY\n")
    out = tmp_path / "walk.bap"
    assert main(["export", str(motion), "-o", str(out)]) == 1
    assert "walk.bvh" in one_error_line(capsys) and not out.exists()


@pytest.mark.parametrize("out, message", [
    ("clip.obj", "cannot export .bap to .obj"),
    ("clip", "cannot export .bap to a file without suffix"),
])
def test_unsupported_pairs_are_one_line(tmp_path, applause, capsys, out, message):
    assert main(["export", applause, "-o", str(tmp_path / out)]) == 1
    assert message in one_error_line(capsys)


def test_bad_input_is_one_line(tmp_path, applause, capsys):
    assert main(["export", str(tmp_path / "none.bap"), "-o", str(tmp_path / "x.glb")]) == 1
    assert "no such file" in one_error_line(capsys)
    broken = tmp_path / "broken.bap"
    broken.write_text("3.1 broken 30 2\n1 1 1\n")
    assert main(["export", str(broken), "-o", str(tmp_path / "x.glb")]) == 1
    assert str(broken) in one_error_line(capsys)
    assert main(["export", applause, "--fps", "10", "-o", str(tmp_path / "x.glb")]) == 1
    assert "fps=10 does not apply to a .bap file" in one_error_line(capsys)
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["export", applause, "-o", str(blocker / "x.bvh")]) == 1
    assert "file is a file, not a folder" in one_error_line(capsys)


@pytest.mark.slow
def test_any_motion_goes_to_any_output(tmp_path, data_file, capsys):
    # one motion opener everywhere (issue 17): what `snhc render` plays, export writes in every
    # format; a .bap -> .bap turns VREng's units and numbering into the standard ones
    walk, idle = str(data_file("bvh/cmu_walk.bvh")), str(data_file("avatars/vrma/idle_loop.vrma"))
    assert main(["export", walk, "--fps", "30", "-q", "-o", str(tmp_path / "walk.glb")]) == 0
    assert (tmp_path / "walk.glb").read_bytes()[:4] == b"glTF"
    assert main(["export", idle, "-q", "-o", str(tmp_path / "idle.bvh")]) == 0
    assert main(["export", walk, "-q", "-o", str(tmp_path / "walk.vrma")]) == 0
    back = snhc.open_motion(tmp_path / "idle.bvh")
    assert back.num_frames == snhc.open_motion(idle).num_frames
    sit = str(data_file("bap/vreng_2020/sit.bap"))
    out = tmp_path / "sit.bap"
    assert main(["export", sit, "--unit", "vreng", "--layout", "vreng-old", "-o", str(out)]) == 0
    assert capsys.readouterr().out == f"wrote {out} ({snhc.read_bap(out).num_frames} frames " \
        f"at {snhc.read_bap(out).fps:g} fps)\n"
    want = snhc.read_bap(sit, unit="vreng", layout="vreng-old")
    assert np.array_equal(snhc.read_bap(out).values, want.values)
    text = tmp_path / "notes.txt"
    text.write_text("hello\n")
    assert main(["export", str(text), "-o", str(tmp_path / "n.glb")]) == 1
    assert "cannot export .txt to .glb: give a .bap, .bvh or .vrma motion" in \
        one_error_line(capsys)
