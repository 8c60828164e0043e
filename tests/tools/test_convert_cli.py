"""`snhc convert` and `snhc info` end to end on real models (in-process CLI calls)."""

from __future__ import annotations

import pytest

from snhc.tools.cli import main


def test_convert_then_info(data_file, tmp_path, capsys):
    out = tmp_path / "nancy"
    assert main(["convert", str(data_file("vrml/nancy_3name3d_v1.2b.wrl")), "-o", str(out)]) == 0
    report = capsys.readouterr().out
    assert "joints     17" in report and "segments   16" in report
    assert "triangles  1796" in report
    assert "segment DEF hanim_c7 is named 'l1'" in report
    assert f"wrote {out}" in report
    assert main(["info", str(out), "--joints"]) == 0
    info = capsys.readouterr().out
    assert "humanoid   Nancy V1.2b" in info
    assert "joints     17" in info and "segments   16" in info
    assert "l_hip" in info and "0.1220 0.8883 -0.0693" in info
    assert "3Name3D" in info  # provenance travels in the pack


def test_convert_reports_mapped_names(data_file, tmp_path, capsys):
    model = data_file("vrml/freewrl_hanim/dilbert_005.wrl")
    assert main(["convert", str(model), "-o", str(tmp_path / "d"), "--progress"]) == 0
    captured = capsys.readouterr()
    assert "l_upperleg -> l_thigh" in captured.out
    assert "62 of the file's 79 Joint nodes" in captured.out
    assert "... parsing dilbert_005.wrl" in captured.err
    assert main(["info", str(tmp_path / "d"), "--segments"]) == 0
    assert "l_thigh" in capsys.readouterr().out


def test_gzipped_x3d_and_skinned_models_convert(data_file, tmp_path, capsys):
    for rel in ("vrml/freewrl_hanim/joe_ss_1.1.wrl", "x3d/BoxMan.x3d"):
        assert main(["convert", str(data_file(rel)), "-o", str(tmp_path / "p"), "-q"]) == 0
        assert capsys.readouterr().out == ""
    assert main(["info", str(tmp_path / "p")]) == 0
    assert "segments   17 (25 meshes, 4 skinned)" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["convert", "nowhere.wrl", "-o", "x"], "nowhere.wrl: no such file"),
        (["convert", ".", "-o", "x"], "is a folder; give a model file"),
        (["convert", "cut.wrl", "-o", "x"], "cut.wrl:2:"),  # line and column of the cut
        (["convert", "box.wrl", "-o", "x"], "no H-Anim humanoid"),
        (["convert", "root.wrl", "-o", "file.txt/pack"], "file.txt is a file, not a folder"),
        (["convert", "root.wrl", "-o", "root.wrl"], "a content pack is a folder"),
        (["info", "nowhere"], "nowhere: no such pack folder or file"),
        (["info", "box.wrl"], "not a valid manifest"),
    ],
)
def test_user_errors_are_one_line(args, words, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "cut.wrl").write_text("#VRML V2.0 utf8\nTransform { children [ Shape {")
    (tmp_path / "box.wrl").write_text("#VRML V2.0 utf8\nShape { geometry Box {} }\n")
    (tmp_path / "file.txt").write_text("not a folder")
    (tmp_path / "root.wrl").write_text(
        '#VRML V2.0 utf8\nPROTO Joint [ exposedField SFString name "" ] { Group {} }\n'
        'Joint { name "HumanoidRoot" }\n'
    )
    assert main(args) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"snhc {args[0]}: error:") and "Traceback" not in err
    assert words in err and err.count("\n") == 1
