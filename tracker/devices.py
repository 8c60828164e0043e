"""Cameras: `--device N` or `--device /dev/videoN`, the list of them, and an open that answers
within two seconds in one line of its own (never OpenCV's log lines).

On Linux a camera is a video4linux node. Its name comes from sysfs and whether it gives
pictures from the driver (`VIDIOC_QUERYCAP`): a webcam has a capture node and often a metadata
node beside it, which OpenCV cannot read. Both are asked without OpenCV, so a missing device
is refused at once; the open itself (OpenCV's V4L2 backend alone, not every backend in turn)
and the first frame run in a thread with a timeout, since a busy or odd device can block. On
other systems the index goes to OpenCV as it is, under the same timeout.

Importing this module needs no OpenCV: `snhc track --list-devices` and the missing-camera
answer cost no cv2 import.
"""

from __future__ import annotations

import contextlib
import fcntl
import glob
import os
import re
import stat
import struct
import sys
import threading
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from snhc.content.errors import ConfigError, SourceError

T = TypeVar("T")
TIMEOUT = 2.0  # seconds: a camera that has not opened and given a frame by then is refused
VIDIOC_QUERYCAP = 0x80685600  # _IOR('V', 0, struct v4l2_capability): 104 bytes
CAP_VIDEO_CAPTURE = 0x00000001
CAP_DEVICE_CAPS = 0x80000000
LINUX = sys.platform.startswith("linux")


@dataclass(frozen=True)
class Device:
    path: str  # /dev/videoN
    index: int | None  # N (OpenCV's index), None for a node with another name
    name: str  # the driver's name for it ("Integrated Camera: Integrated C")
    capture: bool  # it gives pictures (False: a metadata or output node)

    def line(self) -> str:
        what = "camera" if self.capture else "not a camera (no video capture: a metadata node?)"
        return f"{self.path}  {self.name or '(no name)'}: {what}"


def is_device(spec: str | Path | int) -> bool:
    """A camera spec (an index, or a path under /dev that is not a regular file), not a video
    file."""
    if isinstance(spec, int):
        return True
    return str(spec).startswith("/dev/") and not Path(spec).is_file()


def parse_device(text: str | int) -> int | str:
    """'0' -> 0; '/dev/video2' (any path under /dev) as it is; anything else is a ConfigError."""
    value = str(text).strip()
    if value.isdigit():
        return int(value)
    if value.startswith("/dev/"):
        return value
    raise ConfigError(f"--device {text!r}: give a camera number (0, 1, ...) or its device path "
                      "(/dev/video0); a video file is given without --device")


def device_name(spec: int | str) -> str:
    return f"camera {spec}"


def _path(spec: int | str) -> str:
    return f"/dev/video{spec}" if isinstance(spec, int) else spec


def query(path: str) -> Device:
    """What the node at `path` is (name and capture capability), without OpenCV."""
    real = os.path.realpath(path)
    match = re.fullmatch(r"/dev/video(\d+)", real)
    index = int(match.group(1)) if match else None
    name = ""
    if index is not None:
        with contextlib.suppress(OSError):
            name = Path(f"/sys/class/video4linux/video{index}/name").read_text().strip()
    capture = False
    try:
        fd = os.open(real, os.O_RDWR | os.O_NONBLOCK)
    except OSError:
        fd = -1
    if fd >= 0:
        try:
            caps = bytearray(104)
            fcntl.ioctl(fd, VIDIOC_QUERYCAP, caps)
            card = bytes(caps[16:48]).split(b"\0")[0].decode(errors="replace")
            everything, device_caps = struct.unpack_from("<II", caps, 84)
            mine = device_caps if everything & CAP_DEVICE_CAPS else everything
            capture = bool(mine & CAP_VIDEO_CAPTURE)
            name = name or card
        except OSError:
            pass
        finally:
            os.close(fd)
    return Device(path, index, name, capture)


def list_devices() -> list[Device]:
    """Every video4linux node, in number order (Linux; elsewhere an empty list)."""
    if not LINUX:
        return []
    paths = glob.glob("/dev/video*")
    paths.sort(key=lambda p: (len(p), p))
    return [query(p) for p in paths]


def cameras_line() -> str:
    """One clause: the cameras there are, for an error message."""
    if not LINUX:
        return "snhc track --list-devices lists cameras on Linux only; try --device 0, 1, ..."
    found = [d for d in list_devices() if d.capture]
    if not found:
        return ("no camera found on this machine (no /dev/video* node gives pictures); a video "
                "stands in for one: snhc track VIDEO --play")
    return "cameras here: " + ", ".join(f"{d.index if d.index is not None else d.path} "
                                        f"({d.name or d.path})" for d in found)


def check_device(spec: int | str) -> str:
    """The device path (Linux) or index for OpenCV, or a one-line SourceError at once: no such
    device, not a device, not a camera."""
    if not LINUX:
        return str(spec)
    path = _path(spec)
    name = device_name(spec)
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise SourceError(f"{name}: no such device ({path}); {cameras_line()}") from None
    except OSError as exc:
        raise SourceError(f"{name}: {path}: {exc.strerror}") from None
    if not stat.S_ISCHR(mode):
        raise SourceError(f"{name}: {path} is not a device")
    device = query(path)
    if not device.capture:
        raise SourceError(f"{name}: {path} gives no pictures (not a video capture device); "
                          f"{cameras_line()}")
    return path


@contextlib.contextmanager
def quiet_opencv(cv2: Any) -> Iterator[None]:
    """OpenCV's own log lines off for the duration (they are not ours to print)."""
    logging = getattr(getattr(cv2, "utils", None), "logging", None)
    if logging is None:
        yield
        return
    before = logging.getLogLevel()
    logging.setLogLevel(logging.LOG_LEVEL_SILENT)
    try:
        yield
    finally:
        logging.setLogLevel(before)


def within(seconds: float, work: Callable[[], T]) -> tuple[bool, T | None]:
    """Run `work` in a daemon thread; (True, its result) if it ended within `seconds`, else
    (False, None) and it is left to end on its own. Its exception, if any, is raised here."""
    box: dict[str, Any] = {}

    def run() -> None:
        try:
            box["value"] = work()
        except BaseException as exc:  # handed to the caller
            box["error"] = exc

    thread = threading.Thread(target=run, name="snhc-camera-probe", daemon=True)
    thread.start()
    thread.join(seconds)
    if thread.is_alive():
        return False, None
    if "error" in box:
        raise box["error"]
    return True, box.get("value")


def open_camera(cv2: Any, spec: int | str, timeout: float = TIMEOUT) -> Any:
    """An opened `cv2.VideoCapture` of camera `spec` that has delivered a frame, or a
    one-line SourceError within about `timeout` seconds (checks first, then the open and the
    first frame under the timeout)."""
    target = check_device(spec)
    name = device_name(spec)
    backend = cv2.CAP_V4L2 if LINUX else cv2.CAP_ANY

    def start() -> Any:
        cap = cv2.VideoCapture(target if LINUX else int(spec), backend)
        if cap.isOpened():
            cap.set(cv2.CAP_PROP_BUFFERSIZE, 1)  # the newest frame, not a queue of old ones
            if not cap.grab():
                cap.release()
                return "gives no pictures"
        return cap

    with quiet_opencv(cv2):
        done, cap = within(timeout, start)
    if not done:
        raise SourceError(f"{name}: no picture within {timeout:g} s (is another program using "
                          "it?)")
    if isinstance(cap, str):
        raise SourceError(f"{name}: {cap} (is another program using it?)")
    if cap is None or not cap.isOpened():
        raise SourceError(f"{name}: could not be opened (busy: is another program using it?); "
                          f"{cameras_line()}")
    return cap
