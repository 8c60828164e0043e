"""`snhc track` end to end on real video, through the real command-line entry point."""

import subprocess
import sys

import pytest

from snhc.content.bap import read_bap
from snhc.tools.cli import main

WALLFLOWER = "video/wallflower/MovedObject_b00000-b00900_ffv1.avi"


def _snhc(capsys, *args: str) -> subprocess.CompletedProcess:
    """`snhc track ARGS` through the CLI's entry point, in this process (no second start-up
    of Python and torch); an unexpected exception would fail the test, as a traceback would."""
    capsys.readouterr()
    code = main(["track", *args])
    captured = capsys.readouterr()
    return subprocess.CompletedProcess(args, code, captured.out, captured.err)


def test_track_writes_a_bap_and_a_debug_video(data_file, tmp_path, capsys):
    out, dbg, table = tmp_path / "head.bap", tmp_path / "dbg.mp4", tmp_path / "t.csv"
    done = _snhc(capsys, str(data_file(WALLFLOWER)), "--start", "487", "--out", str(out),
                 "--debug-video", str(dbg), "--csv", str(table), "--verbose")
    assert done.returncode == 0, done.stderr
    assert "person first found at frame 6" in done.stdout  # 637..641
    assert "ms per frame: capture" in done.stdout and "moments" in done.stdout
    clip = read_bap(out)
    assert clip.fps == 15 and clip.nbaps == 186 and not clip.warnings
    assert 637 <= clip.frame_numbers[0] <= 641 and clip.frame_numbers[-1] == 900
    assert clip.masks[:, 47:49].all() and not clip.masks[:, :47].any()
    import cv2

    video = cv2.VideoCapture(str(dbg))
    assert int(video.get(cv2.CAP_PROP_FRAME_COUNT)) == 901 - 487
    assert int(video.get(cv2.CAP_PROP_FRAME_WIDTH)) == 320
    # the table: one row per frame after the reference, raw BAPs beside the filtered ones
    import csv

    with open(table) as fh:
        rows = list(csv.DictReader(fh))
    assert [int(r["frame"]) for r in rows] == list(range(637, 901))
    found = [r for r in rows if r["found"] == "1"]
    assert len(found) == len(clip.frame_numbers)
    assert [int(r["bap48"]) for r in found] == clip.values[:, 47].tolist()
    assert any(r["bap48_raw"] != r["bap48"] for r in found)


def test_a_broken_video_ends_with_a_message_and_a_valid_file(data_file, tmp_path, capsys):
    cut = tmp_path / "cut.avi"
    data = data_file(WALLFLOWER).read_bytes()
    cut.write_bytes(data[: int(len(data) * 0.77)])  # stops soon after John walks in
    out = tmp_path / "head.bap"
    done = _snhc(capsys, str(cut), "--start", "487", "--out", str(out))
    assert done.returncode == 1
    assert "error: " in done.stderr and "ended early" in done.stderr
    assert "Traceback" not in done.stderr
    clip = read_bap(out)
    assert 0 < len(clip.frame_numbers) and clip.frame_numbers[0] >= 637


@pytest.mark.parametrize("args, message", [
    ([], "give a VIDEO file or --camera N"),
    (["x.mp4", "--camera", "0"], "give a VIDEO file or --camera N"),
    (["missing.mp4"], "no such video file"),
    (["--camera", "57"], "camera could not be opened"),
    (["v.mp4", "--size", "160"], "bad size"),
    (["v.mp4", "--alpha", "-1"], "--alpha must be positive"),
    (["v.mp4", "--reference-frames", "0"], "--reference-frames must be within 1..33025"),
])
def test_user_mistakes_are_one_line_errors(args, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "v.mp4").write_bytes(b"")
    assert main(["track", *args]) == 1
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_an_absent_camera_leaves_an_empty_valid_file(tmp_path, capsys):
    out = tmp_path / "cam.bap"
    assert main(["track", "--camera", "57", "--out", str(out)]) == 1
    assert "camera could not be opened" in capsys.readouterr().err
    assert len(read_bap(out).frame_numbers) == 0


def test_play_without_a_display_says_so(data_file, capsys, monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["track", str(data_file(WALLFLOWER)), "--play"]) == 1
    err = capsys.readouterr().err
    assert "no display" in err and "snhc track VIDEO --out" in err


def test_help_describes_the_command(capsys):
    with pytest.raises(SystemExit):
        main(["track", "--help"])
    text = capsys.readouterr().out
    for option in ("--camera", "--out", "--play", "--size", "--reference-frames", "--alpha",
                   "--debug-video"):
        assert option in text


@pytest.mark.window
def test_play_drives_the_avatar_live_in_a_window(data_file, tmp_path):
    """Under Xvfb: the tracker thread feeds the player while the window renders."""
    import os
    import shutil

    import cv2

    if shutil.which("xvfb-run") is None:
        pytest.skip("xvfb-run not found (apt-get install -y xvfb xauth)")
    cap = cv2.VideoCapture(str(data_file(WALLFLOWER)))
    for _ in range(622):
        cap.grab()
    clip = tmp_path / "clip.avi"
    out = cv2.VideoWriter(str(clip), cv2.VideoWriter_fourcc(*"FFV1"), 15, (160, 120))
    for _ in range(622, 720):  # 15 empty frames, then John from 637
        out.write(cap.read()[1])
    out.release()
    bap, shot = tmp_path / "live.bap", tmp_path / "shot.png"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    done = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 800x600x24", sys.executable, "-m", "snhc.tools.cli",
         "track", str(clip), "--play", "--reference-frames", "15", "--out", str(bap),
         "--screenshot", str(shot), "--quit-after", "4"],
        env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "quit: time limit" in done.stdout
    clip_read = read_bap(bap, lenient=True)
    assert len(clip_read.frame_numbers) > 10  # tracked live while the window ran
    assert clip_read.frame_numbers[0] >= 637 - 622
    assert shot.is_file()
