"""`snhc track` end to end on real video, through the real command-line entry point."""

import os
import re
import subprocess
import sys

import numpy as np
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


def _cut(video, start: int, count: int, path):
    """Frames start..start+count-1 of VIDEO as a lossless 15 fps clip at PATH, at their size."""
    import cv2

    cap = cv2.VideoCapture(str(video))
    for _ in range(start):
        cap.grab()
    frames = [cap.read()[1] for _ in range(count)]
    cap.release()
    height, width = frames[0].shape[:2]
    out = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"FFV1"), 15, (width, height))
    for frame in frames:
        out.write(frame)
    out.release()
    return path


def _track_under_xvfb(*args: str) -> subprocess.CompletedProcess:
    """`snhc track ARGS` in its own process under Xvfb (a window after EGL can kill one)."""
    import shutil

    if shutil.which("xvfb-run") is None:
        pytest.skip("xvfb-run not found (apt-get install -y xvfb xauth)")
    return subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 800x600x24", sys.executable, "-m", "snhc.tools.cli",
         "track", *args],
        env={**os.environ, "OMP_NUM_THREADS": "1"}, capture_output=True, text=True, timeout=120)


@pytest.mark.slow
def test_track_writes_a_bap_and_a_debug_video(data_file, tmp_path, capsys):
    out, dbg, table = tmp_path / "head.bap", tmp_path / "dbg.mp4", tmp_path / "t.csv"
    done = _snhc(capsys, str(data_file(WALLFLOWER)), "--start", "487", "--out", str(out),
                 "--debug-video", str(dbg), "--csv", str(table), "--verbose")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("method: background (the reference frames 487-636 show an "
                                  "empty, still scene)")
    assert "person first found at frame 6" in done.stdout  # 637..641
    assert f"wrote {out} (" in done.stdout and f"wrote {dbg}" in done.stdout
    assert not list(tmp_path.glob("*.partial.*"))
    assert "ms per frame: capture" in done.stdout and "moments" in done.stdout
    clip = read_bap(out)
    assert clip.fps == 15 and clip.nbaps == 186 and not clip.diagnostics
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


@pytest.mark.slow
def test_a_broken_video_ends_with_a_message_and_a_valid_file(data_file, tmp_path, capsys):
    cut = tmp_path / "cut.avi"
    data = data_file(WALLFLOWER).read_bytes()
    cut.write_bytes(data[: int(len(data) * 0.77)])  # stops soon after John walks in
    out = tmp_path / "head.bap"
    done = _snhc(capsys, str(cut), "--start", "487", "--out", str(out))
    assert done.returncode == 1
    assert "error: " in done.stderr and "ended early" in done.stderr
    assert "Traceback" not in done.stderr
    clip = read_bap(out)  # what was tracked is saved under the name asked for
    assert 0 < len(clip.frame_numbers) and clip.frame_numbers[0] >= 637


@pytest.mark.parametrize("args, message", [
    ([], "give a VIDEO file or --device N"),
    (["x.mp4", "--device", "0"], "give a VIDEO file or --device N"),
    (["--camera", "0"], "--camera N is now --device N"),
    (["missing.mp4"], "no such video file"),
    (["--device", "57"], "camera 57: no such device (/dev/video57)"),
    (["--device", "/dev/video57"], "camera /dev/video57: no such device (/dev/video57)"),
    (["--device", "/dev/null"], "camera /dev/null: /dev/null gives no pictures"),
    (["--device", "cam"], "--device 'cam': give a camera number (0, 1, ...) or its device path"),
    (["v.mp4", "--size", "160"], "bad size"),
    (["v.mp4", "--size", "0x0"], "bad size"),
    (["v.mp4", "--size", "4096x4096"], "the tracker analyses at most 2.1 (1920x1080)"),
    (["v.mp4", "--alpha", "-1"], "--alpha must be a finite number in (0, 1000]"),
    (["v.mp4", "--alpha", "nan"], "--alpha must be a finite number"),
    (["v.mp4", "--alpha", "inf"], "--alpha must be a finite number"),
    (["v.mp4", "--reference-frames", "0"], "--reference-frames must be an integer within 1..33025"),
    (["v.mp4", "--reference-frames", "99999"], "--reference-frames must be an integer"),
    (["v.mp4", "--batch", "0"], "--batch must be within 1..1024"),
    (["v.mp4", "--start", "-3"], "--start must be >= 0"),
    (["v.mp4", "--out", "v.mp4"], "is the input"),
    (["v.mp4", "--out", "."], "is a folder"),
    (["v.mp4", "--csv", "v.mp4/t.csv"], "is a file, not a folder"),
    (["v.mp4", "--out", "a.bap", "--csv", "a.bap"], "given twice"),
    (["v.mp4", "--out", "/dev/full"], "is not a regular file"),
    (["v.mp4", "--csv", "/dev/null"], "is not a regular file"),
    (["v.mp4", "--out", "/dev/null/x.bap"], "is a file, not a folder"),
])
def test_user_mistakes_are_one_line_errors(args, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "v.mp4").write_bytes(b"")
    assert main(["track", *args]) == 1
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and len(err.splitlines()) == 1
    assert (tmp_path / "v.mp4").read_bytes() == b""
    assert not (tmp_path / "out").exists()  # nothing written


@pytest.mark.parametrize("video", ["typo.mp4", "empty.mp4", "noise.mp4"])
@pytest.mark.parametrize("extra", [[], ["--csv", "sub/t.csv"]])
def test_a_bad_video_leaves_an_existing_bap_untouched(video, extra, tmp_path, capsys,
                                                      monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "empty.mp4").write_bytes(b"")
    (tmp_path / "noise.mp4").write_bytes(bytes(range(256)) * 64)  # not a video
    (tmp_path / "keep.bap").write_text("my old head")
    assert main(["track", video, "--out", "keep.bap", *extra]) == 1
    err = capsys.readouterr().err
    assert "snhc track: error: " in err and "Traceback" not in err
    assert (tmp_path / "keep.bap").read_text() == "my old head"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty.mp4", "keep.bap", "noise.mp4"]


@pytest.mark.slow
def test_unwritable_side_outputs_leave_the_bap_untouched(data_file, tmp_path, capsys):
    keep = tmp_path / "keep.bap"
    keep.write_text("my old head")
    (tmp_path / "file").write_text("x")
    video = str(data_file(WALLFLOWER))
    for extra in (["--csv", str(tmp_path / "file" / "t.csv")],
                  ["--debug-video", str(tmp_path / "dbg.txt")]):
        assert main(["track", video, "--start", "487", "--out", str(keep), *extra]) == 1
        err = capsys.readouterr().err
        assert "error: " in err and "Traceback" not in err
        assert keep.read_text() == "my old head"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "keep.bap"]


@pytest.mark.slow
def test_a_start_past_the_end_is_one_line(data_file, capsys):
    assert main(["track", str(data_file(WALLFLOWER)), "--start", "5000"]) == 1
    err = capsys.readouterr().err
    assert "--start 5000 is past the end of MovedObject_b00000-b00900_ffv1.avi (901 frames)" in err


@pytest.mark.slow
def test_background_on_a_webcam_clip_stops_with_one_line(data_file, tmp_path, capsys):
    keep = tmp_path / "keep.bap"
    keep.write_text("my old head")
    code = main(["track", str(data_file("video/headtrackr/capture4.mp4")), "--method",
                 "background", "--out", str(keep)])
    err = capsys.readouterr().err
    assert code == 1 and len(err.splitlines()) == 1, err
    assert "the reference frames 0-149 are not an empty, still scene: something moved" in err
    assert "step out of view" in err and "--start FRAME" in err and "--method face" in err
    assert keep.read_text() == "my old head"  # no misleading .bap


@pytest.mark.slow
def test_ctrl_c_exits_130_and_keeps_the_partial_file(data_file, tmp_path, capsys,
                                                     monkeypatch):
    from snhc.tracker import table

    calls = []

    def write(self, obs):  # the user presses Ctrl-C after 40 tracked frames
        calls.append(obs.frame)
        if len(calls) == 40:
            raise KeyboardInterrupt

    monkeypatch.setattr(table.MeasurementTable, "write", write)
    keep = tmp_path / "keep.bap"
    keep.write_text("my old head")
    code = main(["track", str(data_file(WALLFLOWER)), "--start", "487", "--out", str(keep),
                 "--csv", str(tmp_path / "t.csv")])
    err = capsys.readouterr().err
    assert code == 130
    partial = tmp_path / "keep.partial.bap"
    said = re.search(r"snhc track: interrupted after (\d+) tracked frames; the partial output "
                     r"is kept in (\S+),", err)
    assert said and said[2] == str(partial), err
    assert keep.read_text() == "my old head"
    clip = read_bap(partial, lenient=True)  # every tracked frame, up to the last one
    assert len(clip.frame_numbers) == int(said[1]) > 30 and clip.frame_numbers[-1] == calls[-1]


@pytest.mark.slow
def test_quiet_prints_nothing(data_file, tmp_path, capsys):
    out = tmp_path / "head.bap"
    assert main(["track", str(data_file(WALLFLOWER)), "--start", "487", "--out", str(out),
                 "-q"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
    assert len(read_bap(out).frame_numbers) > 250


def test_an_absent_camera_writes_nothing(tmp_path, capsys):
    out = tmp_path / "cam.bap"
    assert main(["track", "--device", "57", "--out", str(out)]) == 1
    assert "camera 57: no such device" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.slow
@pytest.mark.parametrize("args", [["--device", "0"], ["--device", "/dev/video3", "--play"]])
def test_a_missing_camera_is_one_line_of_ours_before_torch_loads(args, tmp_path):
    """In a fresh process (OpenCV logs to the C stderr, torch takes seconds to load): one line,
    none of OpenCV's, and torch never imported (the answer does not wait for it)."""
    code = ("import sys; from snhc.tools.cli import main; code = main(sys.argv[1:]); "
            "print('torch' in sys.modules); sys.exit(code)")
    done = subprocess.run([sys.executable, "-c", code, "track", *args], capture_output=True,
                          text=True, cwd=tmp_path, timeout=60,
                          env={**os.environ, "DISPLAY": ":0", "OMP_NUM_THREADS": "1"})
    assert done.returncode == 1 and done.stdout == "False\n"
    assert len(done.stderr.splitlines()) == 1 and "no such device" in done.stderr, done.stderr
    assert "WARN" not in done.stderr and "VIDEOIO" not in done.stderr
    assert "a video stands in for one: snhc track VIDEO --play" in done.stderr


def test_list_devices_says_what_there_is(capsys):
    from snhc.tracker.devices import list_devices

    assert main(["track", "--list-devices"]) == 0
    out = capsys.readouterr().out
    devices = list_devices()
    if not devices:
        assert out.startswith("no camera found (no /dev/video* device on this machine)")
    else:
        assert all(d.path in out for d in devices)


def test_without_the_tracker_extra_each_command_says_how_to_install_it(capsys, monkeypatch):
    """torch (or OpenCV) missing, as in a player-only install: one line, no traceback."""
    import importlib.util

    monkeypatch.setenv("DISPLAY", ":0")  # play and track --play get as far as the tracker
    find = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "torch" else find(name, *a))
    for argv in (["track", "--device", "0", "--play"], ["track", "clip.mp4"],
                 ["play", "tracker:0"]):
        assert main(argv) == 1, argv
        err = capsys.readouterr().err
        assert len(err.splitlines()) == 1 and "Traceback" not in err, err
        assert "needs the tracker extra, which is not installed (no torch)" in err
        assert "bash tools/setup.sh live" in err and "pip install 'snhc[tracker]'" in err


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
    for option in ("--device", "--method", "--out", "--play", "--size", "--reference-frames",
                   "--alpha", "--debug-video", "--quiet"):
        assert option in text
    assert "--camera" not in text  # the old name is only explained when used


@pytest.mark.slow
@pytest.mark.window
def test_play_drives_the_avatar_live_in_a_window(data_file, tmp_path):
    """Under Xvfb: the tracker thread feeds the player while the window renders."""
    # 15 empty frames, then John from 637
    clip = _cut(data_file(WALLFLOWER), 622, 720 - 622, tmp_path / "clip.avi")
    bap, shot = tmp_path / "live.bap", tmp_path / "shot.png"
    done = _track_under_xvfb(str(clip), "--play", "--reference-frames", "15", "--out", str(bap),
                             "--screenshot", str(shot), "--quit-after", "10", "-v")
    assert done.returncode == 0, done.stdout + done.stderr
    assert "quit: time limit" in done.stdout
    assert "method: background (the reference frames 0-14 show an empty" in done.stdout
    # the status line told the user what the tracker needed, then what it saw
    statuses = next(line for line in done.stdout.splitlines() if line.startswith("status: "))
    steps = statuses[len("status: "):].split(" | ")
    assert steps[:2] == ["looking for your face", "no face in view: learning the empty "
                         "scene, stay out of view - 1 s"], steps  # no face: the empty scene
    assert "person found" in steps and steps.index("person found") > 1
    # the body plays the built-in idle under the head (its channels bound, -v's report)
    assert "l_hip <- BAP 4, 6" in done.stdout and "skullbase <- BAP 48-50" in done.stdout
    assert re.search(r"quit: time limit; \d+ head poses tracked, \d+ frames drawn", done.stdout)
    clip_read = read_bap(bap, lenient=True)
    assert len(clip_read.frame_numbers) > 10  # tracked live while the window ran
    assert clip_read.frame_numbers[0] >= 637 - 622
    assert shot.is_file()


@pytest.mark.slow
def test_auto_tracks_a_webcam_user_with_the_face_method(data_file, tmp_path, capsys):
    from snhc.tracker.method import face_tracker_class

    if face_tracker_class() is None:
        pytest.skip("the face method is not installed")
    out, table = tmp_path / "head.bap", tmp_path / "t.csv"
    done = _snhc(capsys, str(data_file("video/headtrackr/capture4.mp4")), "--out", str(out),
                 "--csv", str(table))
    assert done.returncode == 0, done.stderr
    first = done.stdout.splitlines()[0]
    assert first.startswith("method: face (the reference frames 0-149 are not an empty scene: "
                            "something moved"), first
    clip = read_bap(out)
    assert clip.frame_numbers[0] < 10 and len(clip.frame_numbers) > 0.9 * 391


@pytest.mark.slow
def test_the_largest_size_tracks_within_a_bounded_memory(data_file, tmp_path):
    """1920x1080 analysis (the largest allowed), default batch: lowered to fit its pixel
    budget; the whole process (Python, torch, the model, the batch) stays under 1.5 GB."""
    # 20 empty frames, then John from 637
    clip = _cut(data_file(WALLFLOWER), 600, 50, tmp_path / "clip.avi")
    # the peak from /proc (VmHWM): ru_maxrss carries the parent's peak (pytest's, grown by the
    # tests before) into a child across fork and exec
    code = ("import sys; from snhc.tools.cli import main; rc = main(sys.argv[1:]); "
            "status = open('/proc/self/status').read(); "
            "print('peak', int(status.split('VmHWM:')[1].split()[0])); sys.exit(rc)")
    done = subprocess.run(
        [sys.executable, "-c", code, "track", str(clip), "--size", "1920x1080",
         "--reference-frames", "20", "--out", str(tmp_path / "h.bap"), "-q"],
        capture_output=True, text=True, timeout=300, env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stderr
    peak_kb = int(done.stdout.split("peak")[-1])
    assert peak_kb < 1.5 * 2**20, f"{peak_kb / 2**20:.2f} GB"


@pytest.mark.slow
@pytest.mark.window
def test_play_shows_the_face_method_live_in_a_window(data_file, tmp_path):
    """Under Xvfb, a webcam clip standing in for the camera: auto sees the seated person's
    face and tracks at once (no empty-scene countdown), and the status line says so."""
    from snhc.tracker.method import face_tracker_class

    if face_tracker_class() is None:
        pytest.skip("the face method is not installed")
    bap = tmp_path / "live.bap"
    done = _track_under_xvfb(str(data_file("video/headtrackr/capture4.mp4")), "--play",
                             "--reference-frames", "30", "--out", str(bap), "--quit-after", "10",
                             "-v", "--debug-video", str(tmp_path / "live.mp4"))
    assert done.returncode == 0, done.stdout + done.stderr
    assert "method: face (a face is in view from the start: frames 0-" in done.stdout
    statuses = next(line for line in done.stdout.splitlines() if line.startswith("status: "))
    steps = statuses[len("status: "):].split(" | ")
    assert steps[0] == "looking for your face", steps
    assert "face found" in steps and not any("empty scene" in step for step in steps)
    assert len(read_bap(bap, lenient=True).frame_numbers) > 10
    assert _frame_width(tmp_path / "live.mp4") == 640  # the face method's own 320x240, drawn x2


def _frame_width(path) -> int:
    import cv2

    video = cv2.VideoCapture(str(path))
    try:
        return int(video.get(cv2.CAP_PROP_FRAME_WIDTH))
    finally:
        video.release()


@pytest.mark.slow
def test_the_analysis_size_is_the_chosen_methods_own(data_file, tmp_path, capsys):
    """No --size: auto picks the face method on a webcam clip and analyses at its 320x240 (the
    debug video is drawn at twice that); an explicit --size still wins."""
    from snhc.tracker.method import face_tracker_class

    if face_tracker_class() is None:
        pytest.skip("the face method is not installed")
    # the person is in view from frame 0
    clip = _cut(data_file("video/headtrackr/capture4.mp4"), 0, 40, tmp_path / "cut.avi")
    for extra, width in (([], 640), (["--size", "160x120"], 320)):
        dbg = tmp_path / f"dbg{width}.mp4"
        done = _snhc(capsys, str(clip), "--reference-frames", "20", "--out",
                     str(tmp_path / f"h{width}.bap"), "--debug-video", str(dbg), *extra)
        assert done.returncode == 0, done.stderr
        assert done.stdout.startswith("method: face"), done.stdout
        assert _frame_width(dbg) == width
        assert len(read_bap(tmp_path / f"h{width}.bap").frame_numbers) > 30


def _openface_cut(data_file, path, frames: int = 60):
    """openface_default with his face moved a third past the frame's left edge from frame 10
    on (an eye out of the frame): a run that can measure almost nothing."""
    import cv2
    import numpy as np

    from snhc.tools.clip_variants import face_centre, write_variant
    from snhc.tracker.face_detect import detect_face

    video = data_file("video/people/openface_default.wmv")
    face = detect_face(cv2.VideoCapture(str(video)).read()[1])
    centre = face_centre(data_file("video/reference/openface_default.ref.csv"))

    def cut(index, t, image):
        dx = 0.0 if index < 10 else 0.2 * face.width - centre[0]
        m = np.array([[1.0, 0.0, dx], [0.0, 1.0, 0.0]], np.float32)
        return cv2.warpAffine(image, m, (image.shape[1], image.shape[0]))

    return write_variant(video, path, cut, frames)


@pytest.mark.slow
def test_a_run_that_could_not_measure_the_face_fails_and_says_why(data_file, tmp_path, capsys):
    from snhc.tracker.method import face_tracker_class

    if face_tracker_class() is None:
        pytest.skip("the face method is not installed")
    clip = _openface_cut(data_file, tmp_path / "cut.avi")
    out = tmp_path / "h.bap"
    done = _snhc(capsys, str(clip), "--method", "face", "--out", str(out))
    assert done.returncode == 1
    assert re.search(r"measured \d+ of 60 frames, held \d+ \(cut by the frame \d+", done.stdout)
    err = [x for x in done.stderr.splitlines() if not x.startswith("tracking ")]  # progress
    assert len(err) == 1, err  # one line: why, and what to try
    assert re.match(r"snhc track: error: only \d+ of the 60 frames since the face was found "
                    r"could be measured \(cut by the frame in \d+\); keep the whole face inside "
                    r"the frame", err[0]), err[0]
    assert f"({out} holds what was written)" in err[0]
    assert read_bap(out).frame_numbers[0] == 0  # the held head is there, and said to be held


@pytest.mark.slow
def test_the_summary_says_how_many_frames_were_measured_and_held(data_file, capsys, tmp_path):
    from snhc.tracker.method import face_tracker_class

    if face_tracker_class() is None:
        pytest.skip("the face method is not installed")
    # the frozen head: liveportrait_d3 (a face filling a square frame) gave 0 on
    # every BAP, every measure held, exit 0 and "tracked 354/354"
    out = tmp_path / "d3.bap"
    done = _snhc(capsys, str(data_file("video/people/liveportrait_d3.mp4")), "--out", str(out))
    assert done.returncode == 0, done.stderr
    line = next(x for x in done.stdout.splitlines() if x.startswith("354 frames read"))
    measured = int(re.search(r"measured (\d+) of 354 frames, held (\d+)", line)[1])
    assert measured >= 0.95 * 354, line
    clip = read_bap(out)
    assert len(clip.frame_numbers) == 354
    for bap in (48, 49, 50):  # roll, turn and nod all move: not a frozen head
        assert np.ptp(clip.values[:, bap - 1]) > 0.05 / 1e-5, bap


def _still(path, size: tuple[int, int], level: int, fourcc: str = "FFV1"):
    """200 frames of one grey `level` at `size`: a scene in which nobody ever appears."""
    import cv2
    import numpy as np

    out = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*fourcc), 15, size)
    for _ in range(200):
        out.write(np.full((size[1], size[0], 3), level, np.uint8))
    out.release()
    return path


@pytest.mark.slow
@pytest.mark.parametrize("scene", ["empty room", "too dark", "1x1 video"])
def test_a_run_that_tracks_nothing_leaves_an_existing_bap(scene, data_file, tmp_path, capsys):
    """Issue 20: a failed run (no person, too dark, a 1x1 video) used to replace an existing
    --out with an empty .bap. Now it writes no .bap at all and says so; the table it was asked
    for (what it saw) is written."""
    video = {"empty room": lambda p: _cut(data_file(WALLFLOWER), 0, 230, p),
             "too dark": lambda p: _still(p, (160, 120), 0),
             "1x1 video": lambda p: _still(p, (1, 1), 128, "MJPG")}[scene](tmp_path / "v.avi")
    keep = tmp_path / "keep.bap"
    keep.write_text("my old head")
    done = _snhc(capsys, str(video), "--out", str(keep), "--csv", str(tmp_path / "t.csv"))
    assert done.returncode == 1 and "Traceback" not in done.stderr
    assert "no person was found" in done.stderr, done.stderr
    assert f"no .bap written; {keep} is as it was" in done.stderr
    assert keep.read_text() == "my old head"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.bap", "t.csv", "v.avi"]


def test_a_missing_body_clip_is_one_line_before_anything_starts(data_file, capsys,
                                                                monkeypatch, tmp_path):
    monkeypatch.setenv("DISPLAY", ":0")  # as far as the window: the clip is checked first
    assert main(["track", str(data_file(WALLFLOWER)), "--play", "--body-clip",
                 str(tmp_path / "nope.bap")]) == 1
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "nope.bap: no such animation file" in err, err


@pytest.mark.parametrize("option", ["--body-clip", "--body"])
def test_a_live_avatar_option_without_the_live_avatar_is_one_line(data_file, capsys, tmp_path,
                                                                 option):
    # `snhc track VIDEO --body-clip walk.bvh` tracked to out/VIDEO_head.bap and said nothing
    # of the clip (which did not even exist): the option was silently ignored
    out = tmp_path / "h.bap"
    assert main(["track", str(data_file(WALLFLOWER)), option, "walk.bvh", "--out",
                 str(out)]) == 1
    err = capsys.readouterr().err
    assert err.splitlines() == [f"snhc track: error: {option} is the live avatar's (with --play "
                                "or --vmc); a run into a .bap writes only the head's BAPs"], err
    assert not out.exists()


def test_a_live_run_that_could_not_measure_the_face_says_where_its_bap_is(tmp_path, capsys):
    """The live end (`--play`, `--vmc`) fails as a file run does: one line, why, what to try
    and which .bap holds what was written (it said only why and what to try)."""
    import argparse
    from collections import Counter
    from types import SimpleNamespace

    from snhc.content.errors import SnhcError
    from snhc.tools.commands.track import _finish
    from snhc.tracker.session import TrackReport

    out = tmp_path / "live.bap"
    report = TrackReport("cut.avi", 30.0, frames_read=150, tracked=17, measured=15, held=135,
                         reasons=Counter({"lost": 135}), subject="face", first_found=0,
                         ended="cut.avi: end of video after 200 frames", written=[out])
    source = SimpleNamespace(report=report, error=report.problem(), choice=None, statuses=[])
    args = argparse.Namespace(quiet=True, verbose=False)
    with pytest.raises(SnhcError) as raised:
        _finish(args, source, "time limit", None, out)
    assert str(raised.value) == (
        "only 15 of the 150 frames since the face was found could be measured (lost in 135); "
        f"face the camera in good light, with nothing covering the face ({out} holds what was "
        "written)")
    source.error = "tracker stopped: the camera vanished"  # any other failure: as it is
    with pytest.raises(SnhcError, match="^tracker stopped: the camera vanished$"):
        _finish(args, source, "time limit", None, out)
