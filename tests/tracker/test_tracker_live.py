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
    assert steps[0] == "learning the empty scene: step out of view - 1 s"
    assert steps[steps.index("person found") - 1] in ("looking for a person", steps[0])
    assert steps[-1] == "person found"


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
    countdown = [f"learning the empty scene: step out of view - {n} s" for n in (4, 3, 2, 1)]
    assert source.statuses == [*countdown, "looking for a person", *countdown,
                               "looking for a person", "person found"]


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
    steps = source.statuses
    assert steps[0].startswith("learning the empty scene")  # auto looks before it chooses
    assert steps[-1] == "face found" and set(steps[steps.index("face found"):]) <= {
        "face found", "looking for a face"}
    assert source.newest() is not None and source.newest().mask[47]
