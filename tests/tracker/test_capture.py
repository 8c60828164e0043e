from pathlib import Path

import numpy as np
import pytest

from snhc.content.errors import SnhcError
from snhc.tracker.capture import VideoSource, parse_size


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
    with pytest.raises(SnhcError, match="camera could not be opened"):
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
    # delivered at the analysis size all the same, then the rest as they come
    from snhc.tracker import capture

    clip = _hd_clip(data_file, tmp_path / "hd.avi", 45)
    src = VideoSource(clip, (160, 120))
    assert src.peek(1) == 1 and src.peek(40) == 40
    held = [image for _, _, image in src._peeked]
    assert sum(image.nbytes for image in held) <= capture.PEEK_BYTES
    assert held[0].shape[1] < 1920 and {image.shape for image in held} == {held[0].shape}
    assert [f.image.shape for f in src.peeked(3)] == [(120, 160, 3)] * 3
    frames = list(src)
    assert [f.index for f in frames] == list(range(45))
    assert {f.image.shape for f in frames} == {(120, 160, 3)}


def test_looking_at_more_frames_than_fit_at_the_analysis_size_is_one_line(data_file, tmp_path):
    clip = _hd_clip(data_file, tmp_path / "hd.avi", 2)
    src = VideoSource(clip, (1920, 1080))
    with pytest.raises(SnhcError, match=r"looking at 150 frames of 1920x1080 first needs 890 "
                       r"MiB, more than the 192 MiB held for it; use --reference-frames 32 or"):
        src.peek(150)
