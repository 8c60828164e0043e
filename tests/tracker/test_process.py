"""The tracker in a process of its own (`snhc track --play`): poses over the pipe into the
window's mailbox, the keys the other way, the results at the end."""

from __future__ import annotations

import time

import pytest

from snhc.tracker.process import LiveOptions, TrackerProcess


@pytest.mark.slow
def test_the_child_tracks_and_the_parent_gets_every_pose_and_the_results(data_file, tmp_path):
    import cv2

    cap = cv2.VideoCapture(str(data_file("video/headtrackr/capture4.mp4")))
    clip = tmp_path / "clip.avi"
    out = cv2.VideoWriter(str(clip), cv2.VideoWriter_fourcc(*"MJPG"), 20, (320, 240))
    for _ in range(80):  # four seconds, a face in view
        out.write(cap.read()[1])
    out.release()
    source = TrackerProcess(str(clip), LiveOptions(tracker={"out": tmp_path / "live.bap"}))
    assert source.fps == 20 and source.status == "starting" and not source.ended
    source.start()
    first = source.wait_newer(0, 60.0)  # the child imports torch, finds the face, tracks
    assert first is not None and first.mask[47]
    source.relearn()  # B: the face method forgets the face and finds it again
    deadline = time.monotonic() + 60
    while not source.ended and time.monotonic() < deadline:
        time.sleep(0.1)
    source.close()
    assert source.ended and source.error is None
    assert source.choice is not None and source.choice.method == "face"
    assert source.report is not None and source.pushed == source.report.tracked > 20
    steps = source.statuses
    found = steps.index("face found")
    assert "looking for a face" in steps[found:]  # the B key reached the child's tracker
    assert steps[-1].startswith("end of video after 80 frames")
    assert (tmp_path / "live.bap").is_file()  # the child wrote the file asked for
