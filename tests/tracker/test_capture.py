from pathlib import Path

import numpy as np
import pytest

from snhc.content.errors import SnhcError
from snhc.tracker.capture import MAX_PIXELS, VideoSource, analysis_size, parse_size


def test_frames_are_resized_with_real_timestamps(data_file):
    src = VideoSource(data_file("video/headtrackr/capture4.mp4"), (160, 120))
    assert src.fps == pytest.approx(20.337, abs=0.01)
    frames = src.read_batch(5)
    assert [f.index for f in frames] == [0, 1, 2, 3, 4]
    assert frames[0].image.shape == (120, 160, 3) and frames[0].image.dtype == np.uint8
    dt = np.diff([f.t for f in frames])
    assert dt == pytest.approx(1 / 20.337, abs=2e-3)  # the container's clock, not a guess
    src.close()


def test_a_truncated_video_ends_as_broken(wallflower, tmp_path):
    cut = tmp_path / "cut.avi"
    data = wallflower.read_bytes()
    cut.write_bytes(data[: len(data) // 10])
    src = VideoSource(cut)
    n = sum(1 for _ in src)
    assert 0 < n < 901
    assert src.broken and "ended early" in src.ended and "of 901" in src.ended


@pytest.mark.slow
def test_a_full_read_is_not_broken(wallflower_clip):
    src = VideoSource(wallflower_clip(0, 230))
    src.skip(5)
    assert [f.index for f in src] == list(range(5, 230))
    assert not src.broken and "end of video" in src.ended


def test_missing_or_undecodable_inputs_are_user_errors(tmp_path):
    with pytest.raises(SnhcError, match="no such video"):
        VideoSource(tmp_path / "nope.mp4")
    junk = tmp_path / "junk.avi"
    junk.write_bytes(b"RIFF" + b"\0" * 500)
    with pytest.raises(SnhcError, match="cannot be decoded"):
        VideoSource(junk)
    with pytest.raises(SnhcError, match=r"camera 57: no such device \(/dev/video57\)"):
        VideoSource(57)


class _DyingCamera:
    """Stands in for a camera's VideoCapture that delivers 3 frames and then disappears."""

    def __init__(self):
        self.left = 3

    def read(self):
        self.left -= 1
        return (self.left >= 0), np.zeros((240, 320, 3), np.uint8)

    def release(self):
        pass


def test_a_camera_that_disappears_ends_as_broken(wallflower):
    src = VideoSource(wallflower)
    src.is_camera, src.name, src._cap = True, "camera 0", _DyingCamera()
    assert len(list(src)) == 3
    assert src.broken and src.ended == "camera 0 stopped delivering frames"


def test_parse_size():
    assert parse_size("320x240") == (320, 240)
    for bad in ("320", "axb", "8x8"):
        with pytest.raises(SnhcError):
            parse_size(bad)


def test_the_analysis_size_bounds_the_long_side_and_keeps_the_aspect_ratio():
    for frame, want in (((640, 480), (320, 240)), ((1920, 1080), (320, 180)),
                        ((1280, 720), (320, 180)), ((720, 1280), (180, 320)),
                        ((512, 512), (320, 320)), ((160, 120), (320, 240))):
        assert analysis_size(frame, (320, 240)) == want
    w, h = analysis_size((160, 120), (1920, 1080))  # 1920x1440 is over the pixel budget
    assert w * h <= MAX_PIXELS and abs(w / h - 4 / 3) < 0.01


def test_a_portrait_video_is_read_upright_at_its_own_shape(data_file, tmp_path):
    from snhc.tools.clip_variants import face_centre, reshaped, write_variant

    centre = face_centre(data_file("video/reference/openface_default.ref.csv"))
    clip = write_variant(data_file("video/people/openface_default.wmv"), tmp_path / "p.avi",
                         reshaped((720, 1280), centre), 5)
    src = VideoSource(clip, (320, 240))
    frames = src.read_batch(5)
    assert src.input_size == (720, 1280) and src.frame_size == (180, 320)
    assert all(f.image.shape == (320, 180, 3) for f in frames)  # not squashed to 320x240


def _hd_clip(data_file, path, frames: int) -> Path:
    """A real webcam clip scaled up to 1920x1080 (MJPG), `frames` long."""
    import cv2

    cap = cv2.VideoCapture(str(data_file("video/headtrackr/capture4.mp4")))
    out = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 20.0, (1920, 1080))
    for _ in range(frames):
        ok, frame = cap.read()
        assert ok
        out.write(cv2.resize(frame, (1920, 1080), interpolation=cv2.INTER_LINEAR))
    out.release()
    cap.release()
    return path


@pytest.mark.slow
def test_a_large_video_is_held_small_enough_while_it_is_looked_at(data_file, tmp_path):
    # 40 frames of 1080p decoded are 249 MB: held at most PEEK_BYTES (192 MiB), scaled, and
    # delivered at the analysis size all the same (its long side 160, 16:9 kept), then the
    # rest as they come
    from snhc.tracker import capture

    clip = _hd_clip(data_file, tmp_path / "hd.avi", 45)
    src = VideoSource(clip, (160, 120))
    assert src.peek(1) == 1 and src.peek(40) == 40
    held = [image for _, _, image, _ in src._peeked]
    assert sum(image.nbytes for image in held) <= capture.PEEK_BYTES
    assert held[0].shape[1] < 1920 and {image.shape for image in held} == {held[0].shape}
    assert [f.image.shape for f in src.peeked(3)] == [(90, 160, 3)] * 3
    frames = list(src)
    assert [f.index for f in frames] == list(range(45))
    assert {f.image.shape for f in frames} == {(90, 160, 3)}


def test_looking_at_more_frames_than_fit_at_the_analysis_size_is_one_line(data_file, tmp_path):
    clip = _hd_clip(data_file, tmp_path / "hd.avi", 2)
    src = VideoSource(clip, (1920, 1080))
    with pytest.raises(SnhcError, match=r"looking at 150 frames of 1920x1080 first needs 890 "
                       r"MiB, more than the 192 MiB held for it; use --reference-frames 32 or"):
        src.peek(150)


@pytest.mark.slow
def test_a_file_standing_in_for_a_camera_drops_what_a_slow_reader_misses(wallflower):
    """realtime: frames come at the file's rate (15 fps); a reader busy for 0.6 s finds the
    frames whose time has passed dropped, as a camera drops them, and counted."""
    import time

    source = VideoSource(wallflower, realtime=True)
    first = [source.read() for _ in range(3)]
    assert [f.index for f in first] == [0, 1, 2] and source.dropped == 0
    assert first[0].captured < first[1].captured < first[2].captured
    time.sleep(0.6)  # the tracker is slow (9 frame periods)
    late = source.read()
    assert source.dropped >= 8 and late.index == 3 + source.dropped
    source.close()


def test_a_camera_counts_the_frames_it_gave_while_the_reader_was_busy(wallflower):
    source = VideoSource(wallflower)  # 15 fps: a period of 66.7 ms
    source._count_missed(0.0, 0.0)
    source._count_missed(0.30, 0.301)  # a frame already waiting, 4.5 periods after the last:
    assert source.dropped == 4  # the camera gave 4 frames in between that nobody read
    source._count_missed(0.31, 0.40)  # the read waited 90 ms: the camera is slow, not us
    assert source.dropped == 4
    source.close()
