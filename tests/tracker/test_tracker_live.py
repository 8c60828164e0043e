"""The tracker as a live source: its own thread, the engine's newest-frame mailbox, no torch
until it starts."""

import subprocess
import sys

from snhc.content.bap import read_bap
from snhc.tracker.live import TrackerSource, parse_spec


def test_importing_the_plugin_does_not_import_torch():
    code = ("import sys, snhc.tracker.live, snhc.engine.sources as s; "
            "assert s.source_class('tracker') is snhc.tracker.live.TrackerSource; "
            "assert 'torch' not in sys.modules, 'torch imported'")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_spec_names_a_camera_or_a_file():
    assert parse_spec("0") == 0 and parse_spec(" 2 ") == 2
    assert parse_spec("clip.mp4") == "clip.mp4"


def test_tracker_thread_pushes_head_baps(wallflower_clip, tmp_path):
    source = TrackerSource(str(wallflower_clip(487, 690)), out=tmp_path / "live.bap",
                           realtime=False)
    assert source.duration is None and source.fps == 15
    assert source.newest() is None
    source.start()
    assert source.wait(timeout=120)
    source.close()
    assert source.error is None, source.error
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
    assert source.wait(timeout=10)
    assert source.report is None or source.report.stopped  # stopped while learning the scene
    assert source.error is None
