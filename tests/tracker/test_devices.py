"""Cameras: device specs, the list, and an open that answers in one line within its timeout
(this machine has no camera: missing devices, /dev/null and a camera that never answers, faked
at OpenCV's door)."""

from __future__ import annotations

import tempfile
import threading
from pathlib import Path

import pytest

from snhc.content.errors import ConfigError, SourceError
from snhc.tracker import devices


def test_a_device_is_a_number_or_a_path_under_dev():
    assert devices.parse_device("0") == 0 and devices.parse_device(" 3 ") == 3
    assert devices.parse_device("/dev/video2") == "/dev/video2"
    with pytest.raises(ConfigError, match="give a camera number"):
        devices.parse_device("webcam")
    assert devices.is_device(0) and devices.is_device("/dev/video2")
    assert not devices.is_device("clip.mp4")


@pytest.mark.skipif(not Path("/dev/shm").is_dir(), reason="no /dev/shm here")
def test_a_video_file_under_dev_is_still_a_file():
    with tempfile.NamedTemporaryFile(dir="/dev/shm", suffix=".mp4") as fh:
        assert not devices.is_device(fh.name)  # a regular file, not a camera


@pytest.mark.skipif(not devices.LINUX, reason="video4linux is Linux's")
def test_what_is_not_a_camera_is_refused_before_opencv():
    with pytest.raises(SourceError, match=r"camera 41: no such device \(/dev/video41\)"):
        devices.check_device(41)
    with pytest.raises(SourceError, match="/dev/null gives no pictures"):
        devices.check_device("/dev/null")
    with pytest.raises(SourceError, match="is not a device"):
        devices.check_device("/dev/shm")
    assert devices.query("/dev/null").capture is False


class _NeverAnswers:
    """A cv2 whose camera open blocks, as a busy or odd device can."""

    CAP_V4L2 = CAP_ANY = CAP_PROP_BUFFERSIZE = 0
    release = threading.Event()

    def VideoCapture(self, *args):  # noqa: N802 (cv2's name)
        self.release.wait(30)
        raise RuntimeError("released")


def test_a_camera_that_never_answers_is_one_line_after_the_timeout(monkeypatch):
    monkeypatch.setattr(devices, "check_device", lambda spec: "/dev/video9")
    fake = _NeverAnswers()
    try:
        with pytest.raises(SourceError, match=r"camera 9: no picture within 0.2 s \(is another "
                                              r"program using it\?\)"):
            devices.open_camera(fake, 9, timeout=0.2)
    finally:
        fake.release.set()


def test_a_camera_that_opens_but_gives_no_picture_is_one_line(monkeypatch):
    monkeypatch.setattr(devices, "check_device", lambda spec: "/dev/video9")

    class Busy:
        def isOpened(self):  # noqa: N802
            return True

        def set(self, *a):
            return True

        def grab(self):
            return False

        def release(self):
            pass

    class Cv2:
        CAP_V4L2 = CAP_ANY = CAP_PROP_BUFFERSIZE = 0

        def VideoCapture(self, *args):  # noqa: N802
            return Busy()

    with pytest.raises(SourceError, match="camera 9: gives no pictures"):
        devices.open_camera(Cv2(), 9)
