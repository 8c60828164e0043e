"""What the commands read (`tools/commands/inputs.py`): a .bvh wherever a motion is taken,
and what reading found printed one way (`warning:` on stderr, `note:` on stdout, -q: neither).
"""

from __future__ import annotations

import imageio
import pytest

from snhc.tools.cli import main


@pytest.fixture
def walk(data_file) -> str:
    return str(data_file("bvh/cmu_walk.bvh"))


@pytest.mark.slow
def test_render_takes_a_bvh_at_its_own_rate_or_resampled(tmp_path, walk, capsys):
    assert main(["render", walk, "--size", "64x48", "--frames", "0:3", "-o",
                 f"{tmp_path / 'own'}/"]) == 0
    out = capsys.readouterr().out
    assert "note: " in out and "bvh/mapping" not in out and "CMU/Daz names: 19 joints" in out
    assert "(3 frames 0..2, 64x48, 120 fps)" in out  # the take's own 120 fps
    assert main(["render", walk, "--fps", "30", "--size", "64x48", "-q", "-o",
                 str(tmp_path / "walk.mp4")]) == 0
    assert capsys.readouterr() == ("", "")  # -q: no note, no progress, no summary
    reader = imageio.get_reader(str(tmp_path / "walk.mp4"))
    assert reader.get_meta_data()["fps"] == 30 and sum(1 for _ in reader) == 86  # 2.86 s at 30


def test_with_takes_a_bvh_beside_a_bap(tmp_path, walk, applause, capsys):
    out = tmp_path / "two"
    assert main(["render", applause, "--with", f"{walk}@0.5", "--size", "96x64",
                 "--frames", "0:2", "-o", f"{out}/"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["frame_00000.png", "frame_00001.png"]
    assert "CMU/Daz names" in capsys.readouterr().out


def test_an_option_the_format_does_not_take_is_one_line(tmp_path, walk, applause, capsys):
    assert main(["render", applause, "--fps", "30", "-o", str(tmp_path / "a.mp4")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "fps=30 does not apply to a .bap file" in err
    assert main(["render", walk, "--unit", "vreng", "-o", str(tmp_path / "a.mp4")]) == 1
    assert "unit='vreng' does not apply to a .bvh file" in capsys.readouterr().err
    not_motion = tmp_path / "notes.txt"
    not_motion.write_text("hello\n")
    assert main(["render", str(not_motion), "-o", str(tmp_path / "a.mp4")]) == 1
    err = capsys.readouterr().err
    assert "not a motion file snhc reads (give a .bap, .bvh or .vrma file)" in err
    assert not list(tmp_path.glob("a.*"))


def test_warnings_go_to_stderr_and_q_silences_them(tmp_path, applause, nancy, capsys):
    args = ["render", applause, "--body", nancy, "--size", "64x48", "--frames", "0:1"]
    assert main([*args, "-o", f"{tmp_path / 'loud'}/"]) == 0
    loud = capsys.readouterr()
    assert loud.err.startswith("warning: segment DEF hanim_c7 is named 'l1'")
    assert "warning:" not in loud.out
    assert main([*args, "-q", "-o", f"{tmp_path / 'quiet'}/"]) == 0
    assert capsys.readouterr() == ("", "")


def test_a_bap_files_warning_names_the_file(tmp_path, capsys):
    bap = tmp_path / "short.bap"
    bap.write_text("3.1 short 25 9\n" + "0 " * 185 + "0\n0\n")  # declares 9, holds 1
    assert main(["render", str(bap), "--size", "64x48", "-o", f"{tmp_path / 'f'}/"]) == 0
    assert f"warning: {bap}: the header declares 9 frames; the file holds 1\n" in \
        capsys.readouterr().err


def test_export_takes_q(tmp_path, walk, applause, capsys):
    assert main(["export", walk, "-q", "-o", str(tmp_path / "walk.bap")]) == 0
    assert main(["export", applause, "-q", "-o", str(tmp_path / "clap.glb")]) == 0
    assert capsys.readouterr() == ("", "")
    assert (tmp_path / "walk.bap").stat().st_size > 10_000
    assert (tmp_path / "clap.glb").read_bytes()[:4] == b"glTF"
    assert main(["export", walk, "-o", str(tmp_path / "again.bap")]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"note: {walk}: CMU/Daz names") and "wrote " in out


def test_a_body_with_nothing_to_draw_names_its_missing_inline_files(tmp_path, data_file,
                                                                    applause, capsys):
    # joe Inlines its geometry from BParts/*.wrl files that are not beside it (issue 20): the
    # render says which, as convert does, even with -q
    joe = str(data_file("vrml/freewrl_hanim/joe_1.1.wrl"))
    assert main(["render", applause, "--body", joe, "-q", "-o", str(tmp_path / "j.mp4")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "has no triangles to draw" in err
    assert "47 Inline file(s) not found" in err and "BParts/lod0/joe_hip.wrl" in err
    assert not list(tmp_path.iterdir())


def test_a_motion_that_is_not_a_regular_file_is_called_that(tmp_path, capsys):
    import os

    fifo = tmp_path / "pipe.bap"
    os.mkfifo(fifo)
    assert main(["render", str(fifo), "-o", str(tmp_path / "p.mp4")]) == 1
    err = capsys.readouterr().err
    assert f"{fifo}: not a regular file" in err and "no such" not in err
    assert main(["render", str(tmp_path / "gone.bap"), "-o", str(tmp_path / "p.mp4")]) == 1
    assert "gone.bap: no such animation file" in capsys.readouterr().err


def test_bap_info_describes_a_bvh_or_vrma_as_the_baps_it_becomes(tmp_path, walk, data_file,
                                                                 applause, nancy, capsys):
    # a .bvh was read as a .bap ("the header must be 'version name fps nframes'")
    assert main(["bap-info", walk]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{walk}\n") and "120 fps, 344 frames, 2.87 s" in out
    assert "l_hip_flexion" in out and "problems: none" in out
    assert "note: CMU/Daz names: 19 joints mapped" in out  # on the built-in avatar
    assert main(["bap-info", walk, "--body", nancy]) == 0
    assert "note: CMU/Daz names: 16 joints mapped" in capsys.readouterr().out
    idle = str(data_file("avatars/vrma/idle_loop.vrma"))
    assert main(["bap-info", idle, "--unit", "vreng"]) == 1
    assert "unit='vreng' does not apply to a .vrma file" in capsys.readouterr().err
    assert main(["bap-info", applause, "--body", nancy]) == 1
    assert "--body applies to a .bvh or .vrma" in capsys.readouterr().err
    odd = tmp_path / "odd.bvh"  # a joint name with a terminal escape is printed escaped
    odd.write_text(open(walk).read().replace("lFoot", "lF\x1b[2Joot"))
    assert main(["bap-info", str(odd)]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "lF\\x1b[2Joot" in out
