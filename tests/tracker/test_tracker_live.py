"""The tracker as a live source: its own thread, the engine's newest-frame mailbox, no torch
until it starts."""

import subprocess
import sys

import pytest

from snhc.content.bap import read_bap
from snhc.tracker.live import TrackerSource, parse_spec


def _run(source: TrackerSource) -> None:
    """Track the whole video in the source's thread; the run must end without an error."""
    source.start()
    assert source.wait(timeout=120)
    source.close()
    assert source.error is None, source.error


@pytest.mark.slow
def test_importing_the_plugin_does_not_import_torch():
    code = ("import sys, snhc.tracker.live, snhc.engine.sources as s; "
            "assert s.source_class('tracker') is snhc.tracker.live.TrackerSource; "
            "assert 'torch' not in sys.modules, 'torch imported'")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_spec_names_a_camera_or_a_file():
    assert parse_spec("0") == 0 and parse_spec(" 2 ") == 2
    assert parse_spec("clip.mp4") == "clip.mp4"


@pytest.mark.slow
def test_tracker_thread_pushes_head_baps(wallflower_clip, tmp_path):
    source = TrackerSource(str(wallflower_clip(487, 690)), out=tmp_path / "live.bap",
                           realtime=False)
    assert source.duration is None and source.fps == 15
    assert source.newest() is None
    _run(source)
    newest = source.newest()
    assert newest is not None and newest.mask[47] and newest.mask[48]
    clip = read_bap(tmp_path / "live.bap")
    # every tracked frame was pushed; the mailbox holds the last one
    assert newest.frame_number == clip.frame_numbers[-1]
    assert newest.serial == len(clip.frame_numbers) == source.report.tracked
    assert (newest.values[47:49] == clip.values[-1, 47:49]).all()


@pytest.mark.slow
def test_closing_stops_the_thread_early(wallflower_clip):
    source = TrackerSource(str(wallflower_clip(487, 690)), realtime=True)  # 13 s at 15 fps
    source.start()
    source.close()
    assert source.wait(timeout=60)  # a limit against a hang, not a budget
    assert source.report is None or source.report.stopped  # stopped while learning the scene
    assert source.error is None


@pytest.mark.slow
def test_the_status_says_what_the_tracker_needs_then_what_it_sees(wallflower_clip):
    """A video stands in for the camera: 15 empty frames, then John from frame 15."""
    from snhc.tracker.pipeline import TrackerConfig

    source = TrackerSource(str(wallflower_clip(622, 700)), realtime=False,
                           config=TrackerConfig(reference_frames=15))
    assert source.status == "starting"
    _run(source)
    assert source.choice.method == "background"
    steps = source.statuses
    assert steps[:2] == ["looking for your face",  # auto looks for a seated person first
                         "no face in view: learning the empty scene, stay out of view - 1 s"]
    assert steps[steps.index("person found") - 1] in ("scene learned: come into view", steps[1])
    assert steps[-2:] == ["person found", "end of video after 78 frames - the "
                          "avatar holds its last pose"]  # the end said, not a frozen "found"


@pytest.mark.slow
def test_b_learns_the_empty_scene_again_and_n_takes_a_neutral(wallflower_clip):
    """B in the middle of a run: the tracker counts down a new reference phase (in the
    tracking thread, between frames), then finds the person; N starts a new neutral."""
    from snhc.tracker.pipeline import TrackerConfig

    source = TrackerSource(str(wallflower_clip(400, 760)), realtime=False,
                           config=TrackerConfig(reference_frames=50))
    neutral = []

    def press(obs):  # B at video frame 460 (the room still empty), N at 700 (John seated)
        if obs.frame == 60:
            source.relearn()
        if obs.frame == 300:
            source.recalibrate()
        if obs.frame == 301:
            neutral.append(source.tracker.default_ratio)
        push(obs)

    push, source._push = source._push, press
    _run(source)
    assert source.report.reference_frames == 100  # the first phase and the new one
    assert neutral == [None]  # the Default Ratio is being measured again
    assert source.tracker.default_ratio is not None
    first, again = ([f"{why}learning the empty scene, stay out of view - {n} s"
                     for n in (4, 3, 2, 1)] for why in ("no face in view: ", ""))
    assert source.statuses == ["looking for your face", *first, "scene learned: come into view",
                               *again, "scene learned: come into view", "person found",
                               "end of video after 360 frames - the avatar "
                               "holds its last pose"]


def test_the_player_passes_b_and_the_status_to_its_sources():
    from snhc.engine.engine import Engine
    from snhc.engine.player import Player
    from snhc.engine.sources.live import LiveSource

    class Probe(LiveSource):
        relearned = 0

        def relearn(self):
            self.relearned += 1

        @property
        def status(self):
            return "person found"

    from snhc.content.load import load_body

    engine = Engine()
    body = load_body(None)
    probe = Probe(fps=15.0, name="probe")
    engine.add_lineup(body, [(probe, 0.0)])
    player = Player(engine, engine.make_clock(), "probe")
    player.on_key("b")
    assert probe.relearned == 1
    assert player.frame().endswith("  person found")


@pytest.mark.slow
def test_a_webcam_user_gets_the_face_method_live(data_file):
    from snhc.tracker.method import face_tracker_class

    if face_tracker_class() is None:
        import pytest

        pytest.skip("the face method is not installed")
    source = TrackerSource(str(data_file("video/headtrackr/capture4.mp4")), realtime=False)
    _run(source)
    assert source.choice.method == "face"
    assert source.choice.reason.startswith("a face is in view from the start: frames 0-")
    steps = source.statuses
    assert steps[0] == "looking for your face"  # and at once the face method: no countdown
    assert not any("empty scene" in step for step in steps)
    assert steps[-2] == "face found" and set(steps[1:-1]) <= {
        "face found", "looking for a face", "holding: lost", "holding: cut by the frame",
        "holding: face too close", "holding: jump"}
    assert steps[-1].startswith("end of video after ")
    assert source.newest() is not None and source.newest().mask[47]
    assert source.report.first_found == 0  # the frames looked at first are tracked too


@pytest.mark.slow
def test_the_live_status_says_why_the_head_is_held(data_file, tmp_path):
    """A face that leaves the frame sideways and comes back: the status line says "holding:
    cut by the frame" while it is out, not "face found"."""
    from snhc.tracker.method import face_tracker_class

    if face_tracker_class() is None:
        pytest.skip("the face method is not installed")
    import cv2

    from snhc.tools.clip_variants import face_centre, leave, write_variant
    from snhc.tracker.face_detect import detect_face

    video = data_file("video/people/openface_default.wmv")
    box = detect_face(cv2.VideoCapture(str(video)).read()[1])
    centre = face_centre(data_file("video/reference/openface_default.ref.csv"))
    clip = write_variant(video, tmp_path / "leave.avi", leave(centre, box.width), 90)
    source = TrackerSource(str(clip), realtime=False, method="face")
    _run(source)
    steps = source.statuses
    assert "holding: cut by the frame" in steps, steps
    assert steps[-2] == "face found"  # back in the frame
    assert steps[-1].startswith("end of video after ")
    assert source.report.held > 0 and source.report.reasons["cut by the frame"] > 0


@pytest.mark.slow
def test_a_video_standing_in_for_a_camera_drops_the_frames_a_slow_tracker_misses(data_file):
    """At its own rate, as a camera: the tracker slowed to ~8 frames a second (a sleep per
    frame) tracks about a third of capture4's 20 and says it is behind, with the rates."""
    import time

    source = TrackerSource(str(data_file("video/headtrackr/capture4.mp4")), realtime=True,
                           method="face")
    push, behind = source._push, []

    def slow(obs):
        time.sleep(0.12)
        push(obs)
        behind.append(source.behind)

    source._push = slow
    source.start()
    time.sleep(4.0)
    source.close()
    assert source.report is not None and source.report.stopped
    assert source._source.dropped > 20  # a camera would have dropped them too
    assert source.report.dropped == source._source.dropped
    said = [b for b in behind if b]
    assert said and said[-1].startswith("tracker behind: ") and said[-1].endswith(
        f" of {source.fps:.0f} frames a second")
    assert int(said[-1].split()[2]) <= 9
    assert "tracker behind" in source.statuses[-1]


def test_the_burst_after_the_first_look_is_not_the_tracker_falling_behind(data_file,
                                                                          monkeypatch):
    """Live auto reads 15 frames ahead to look for a face; tracking them is a burst, and the
    camera's frames of that time are dropped once when it catches up. Neither is the tracker's
    rate: seen as "tracker behind: 32 of 20 frames a second" on every live start. Then a
    tracker that keeps one frame in two is behind, at half the camera's rate."""
    from types import SimpleNamespace

    import snhc.tracker.live as live

    now = [1.0]
    monkeypatch.setattr(live, "time", SimpleNamespace(perf_counter=lambda: now[0]))
    source = TrackerSource(str(data_file("video/headtrackr/capture4.mp4")), realtime=True)
    source._live_from = 15  # as `_run` sets it: frames 0-14 were read ahead by the look
    source.tracker = SimpleNamespace(status="face found", reference_needed=0)
    said = []

    def observe(frame: int, at: float, dropped: int) -> None:
        now[0], source._source.dropped = at, dropped
        source._push(SimpleNamespace(frame=frame, found=True, values=None, mask=None))
        said.append(source.behind)

    for k in range(15):  # the held frames, tracked in a tenth of a second
        observe(k, 1.0 + k / 150, 0)
    period = 1 / source.fps
    frame, at = 35, 1.15  # the catch-up: 20 frames dropped once
    for _ in range(60):  # three seconds keeping up
        observe(frame, at, 20)
        frame, at = frame + 1, at + period
    assert not any(said), set(said)
    for k in range(60):  # then one frame in two dropped
        observe(frame, at, 20 + k)
        frame, at = frame + 2, at + 2 * period
    assert said[-1] == f"tracker behind: {source.fps / 2:.0f} of {source.fps:.0f} frames a second"
    assert source.statuses[-1] == "face found  tracker behind"
    source.error = "only 15 of the 150 frames since the face was found could be measured"
    source._note()  # the run's end: its failure alone, not "... tracker behind" after it
    assert source.statuses[-1] == source.error


@pytest.mark.slow
def test_the_body_breathes_under_the_live_head(data_file):
    """The tracked head over the built-in idle: the head's channels are the tracker's newest,
    the idle moves the rest (the hips shift, the chest breathes) whatever the head does."""
    import numpy as np

    from snhc.content.bap import UNIT_SI
    from snhc.engine.mixer import layered
    from snhc.engine.sources import open_source
    from snhc.tools.commands.track import IDLE_BAP

    source = TrackerSource(str(data_file("video/headtrackr/capture4.mp4")), realtime=False)
    mixer = layered(open_source(IDLE_BAP), source)
    _run(source)
    head = source.newest()
    times = np.arange(0.0, 8.0, 0.5)
    values = mixer.values(times)
    np.testing.assert_allclose(values[:, 47:50], np.broadcast_to(head.values[47:50] * UNIT_SI[
        47:50], (len(times), 3)))
    assert np.ptp(values[:, 181]) > 0.03  # the pelvis goes 18 mm each way (metres)
    assert np.ptp(values[:, 88]) > np.radians(1.0)  # vt6_tilt: the chest lifts
