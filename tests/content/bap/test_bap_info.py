"""`snhc bap-info`: header, duration, moving BAPs with ranges, problems."""

from __future__ import annotations

import re

import pytest

from snhc.tools.cli import main


def test_describes_the_epfl_applause(data_file, capsys):
    assert main(["bap-info", str(data_file("bap/epfl_1998/applause.bap"))]) == 0
    out = capsys.readouterr().out
    assert "version 3.1, 186 BAPs per mask, sequence 'u_applause.TRK'" in out
    assert "30 fps, 59 frames (header: 59), 1.97 s" in out
    assert "moving BAPs: 44" in out
    line = next(ln for ln in out.splitlines() if "r_elbow_flexion" in ln)
    assert line.split()[:6] == ["39", "r_elbow_flexion", "5.00", "..", "95.40", "deg"]
    assert "problems: none" in out


def test_translations_in_mm_and_vreng_options(data_file, capsys):
    path = str(data_file("bap/vreng_2020/sit.bap"))
    assert main(["bap-info", path]) == 0
    out = capsys.readouterr().out
    assert "unit='vreng'" in out and "layout='vreng-old'" in out
    assert main(["bap-info", path, "--unit", "vreng", "--layout", "vreng-old"]) == 0
    out = capsys.readouterr().out
    hip = next(ln for ln in out.splitlines() if "l_hip_flexion" in ln).split()
    assert hip[2:6] == ["-90.00", "..", "0.00", "deg"]
    assert "HumanoidRoot_tr_vertical" in out and " mm " in out
    assert "problems: none" in out


def test_a_malformed_file_reports_the_error_then_a_lenient_view(data_file, capsys):
    assert main(["bap-info", str(data_file("bap/vreng_2020/c1_roll.bap"))]) == 1
    out = capsys.readouterr().out
    assert out.startswith("error: ") and ":2:1: frame index 0 (frame number 0)" in out
    assert "35 frames (header: 37)" in out and "skipped 2 malformed frame(s)" in out
    assert main(["bap-info", "--lenient", str(data_file("bap/vreng_2020/c1_roll.bap"))]) == 0


def test_a_missing_file_is_one_clear_line(tmp_path, capsys):
    assert main(["bap-info", str(tmp_path / "none.bap")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("snhc bap-info: error: ") and "cannot read the file" in err
    assert "Traceback" not in err


def test_a_face_animation_file_is_one_clear_line(data_file, capsys):
    assert main(["bap-info", str(data_file("bap/vreng_2020/anger.fap"))]) == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith("snhc bap-info: error: ") and ".fap (face animation)" in \
        captured.err and "Traceback" not in captured.err


def test_a_value_out_of_range_is_named(tmp_path, capsys):
    path = tmp_path / "big.bap"
    path.write_text("3.1 x 30 1\n" + " ".join(["1"] + ["0"] * 185) + "\n0 99999999999\n")
    assert main(["bap-info", str(path)]) == 1
    captured = capsys.readouterr()
    assert ("big.bap:3:3: frame index 0 (frame number 0): value '99999999999' has more than 10 "
            "digits") in captured.err


@pytest.mark.slow
def test_every_real_file_gets_a_summary_or_one_error_line(shared_data, capsys):
    """All 291 files of the three folders (.bap, .fap, .bap.31, ...): never a traceback."""
    files = sorted(p for folder in ("epfl_1998", "vreng_2020", "vreng_head")
                   for p in (shared_data / "bap" / folder).iterdir())
    assert len(files) > 280
    codes = {}
    for path in files:
        code = main(["bap-info", str(path)])
        out, err = capsys.readouterr()
        codes[code] = codes.get(code, 0) + 1
        if code == 0:
            assert err == "" and "moving BAPs: " in out and " fps, " in out, path
        elif path.suffix == ".fap" or path.name == "reset.bap.old":  # no frame reads
            assert out == "" and err.count("\n") == 1, path
            assert re.match(rf"snhc bap-info: error: {re.escape(str(path))}:\d+:1: frame index 0",
                            err), path
            assert path.suffix != ".fap" or ".fap (face animation)" in err, path
        else:  # the malformed sweeps: the error, then a lenient description
            assert out.startswith("error: ") and "moving BAPs: 1" in out, path
    assert codes == {0: 116, 1: 147 + 1 + 27}  # + reset.bap.old, + the .fap files
