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


@pytest.mark.slow
def test_gzipped_x3d_and_skinned_models_convert(data_file, tmp_path, capsys):
    for rel in ("vrml/freewrl_hanim/SphereMan_1.1.wrl", "x3d/BoxMan.x3d"):
        assert main(["convert", str(data_file(rel)), "-o", str(tmp_path / "p"), "-q"]) == 0
        assert capsys.readouterr().out == ""
    assert main(["info", str(tmp_path / "p")]) == 0
    assert "segments   17 (25 meshes, 4 skinned)" in capsys.readouterr().out


@pytest.mark.parametrize("name", ["joe_1.1", "joe_ss_1.1", "nana_1.1", "surprise"])
def test_a_model_whose_inline_geometry_is_missing_is_an_error_naming_it(data_file, tmp_path,
                                                                        capsys, name):
    # their BParts/lod0/*.wrl files are not beside them: 0 triangles, and -q used to hide it
    model = data_file(f"vrml/freewrl_hanim/{name}.wrl")
    assert main(["convert", str(model), "-o", str(tmp_path / "p"), "-q"]) == 1
    captured = capsys.readouterr()
    assert captured.out == "" and len(captured.err.splitlines()) == 1
    assert "nothing to draw (" in captured.err and "Inline file(s) not loaded (not beside " \
        "it, or refused: see -v): BParts/lod0/" in captured.err
    assert "--skeleton-only" in captured.err
    assert not (tmp_path / "p").exists()
    assert main(["convert", str(model), "-o", str(tmp_path / "p"), "--skeleton-only"]) == 0
    out = capsys.readouterr().out
    assert "Inline file(s) not found: their geometry is missing (BParts/lod0/" in out
    assert (tmp_path / "p" / "manifest.json").is_file()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["convert", "nowhere.wrl", "-o", "x"], "nowhere.wrl: no such file"),
        (["convert", ".", "-o", "x"], "is a folder; give a model file"),
        (["convert", "cut.wrl", "-o", "x"], "cut.wrl:2:"),  # line and column of the cut
        (["convert", "box.wrl", "-o", "x"], "no H-Anim humanoid"),
        (["convert", "root.wrl", "-o", "file.txt/pack", "--skeleton-only"],
         "file.txt is a file, not a folder"),
        (["convert", "root.wrl", "-o", "root.wrl", "--skeleton-only"],
         "a content pack is a folder"),
        (["info", "nowhere"], "nowhere: no such body"),
        (["info", "box.wrl"], "no H-Anim humanoid"),  # a model, converted as --body would be
        (["info", "clip.bap"], "clip.bap: not a body snhc reads"),
    ],
)
def test_user_errors_are_one_line(args, words, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "cut.wrl").write_text("#VRML V2.0 utf8\nTransform { children [ Shape {")
    (tmp_path / "box.wrl").write_text("#VRML V2.0 utf8\nShape { geometry Box {} }\n")
    (tmp_path / "file.txt").write_text("not a folder")
    (tmp_path / "clip.bap").write_text("3.1 clip 30 1\n")
    (tmp_path / "root.wrl").write_text(
        '#VRML V2.0 utf8\nPROTO Joint [ exposedField SFString name "" ] { Group {} }\n'
        'Joint { name "HumanoidRoot" }\n'
    )
    assert main(args) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"snhc {args[0]}: error:") and "Traceback" not in err
    assert words in err and err.count("\n") == 1


def test_info_takes_a_model_as_body_does(data_file, capsys):
    # one body loader (issue 17): what --body takes, info describes; a model's warnings go to
    # stderr as every command prints them
    assert main(["info", str(data_file("vrml/nancy_3name3d_v1.2b.wrl"))]) == 0
    printed = capsys.readouterr()
    assert "humanoid   Nancy V1.2b" in printed.out and "joints     17" in printed.out
    assert printed.err.startswith("warning: ") and "hanim_c7" in printed.err
