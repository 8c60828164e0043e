"""Real-video fixtures for the tracker tests: short clips cut from Wallflower into tmp_path,
and the composite with exact ground truth, generated once per session by make_composite.py.

Nothing is copied into the project: clips are written to pytest's temporary folders.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")
WALLFLOWER = "video/wallflower/MovedObject_b00000-b00900_ffv1.avi"


@pytest.fixture(scope="session", autouse=True)
def _one_thread():
    torch = pytest.importorskip("torch")
    torch.set_num_threads(1)


@pytest.fixture
def wallflower(data_file) -> Path:
    return data_file(WALLFLOWER)


def write_clip(src: Path, dst: Path, start: int, stop: int, fps: float = 15.0) -> Path:
    """Frames start..stop-1 of `src` as a lossless FFV1 .avi at `dst`."""
    import cv2

    cap = cv2.VideoCapture(str(src))
    for _ in range(start):
        cap.grab()
    ok, frame = cap.read()
    h, w = frame.shape[:2]
    out = cv2.VideoWriter(str(dst), cv2.VideoWriter_fourcc(*"FFV1"), fps, (w, h))
    for _ in range(start, stop):
        out.write(frame)
        ok, frame = cap.read()
        if not ok:
            break
    out.release()
    cap.release()
    return dst


@pytest.fixture(scope="session")
def _clip_cache(shared_data, tmp_path_factory):
    return {}, tmp_path_factory.mktemp("clips")


@pytest.fixture
def wallflower_clip(wallflower, _clip_cache):
    """`wallflower_clip(start, stop)` -> a short real clip (written once per session)."""
    cache, folder = _clip_cache

    def make(start: int, stop: int) -> Path:
        if (start, stop) not in cache:
            cache[start, stop] = write_clip(wallflower, folder / f"wf_{start}_{stop}.avi",
                                            start, stop)
        return cache[start, stop]

    return make


@pytest.fixture(scope="session")
def composite(shared_data, tmp_path_factory) -> Path:
    """The composite (real background, keyed real talker, known roll) in a temp folder."""
    tool = shared_data.parent / "tools" / "make_composite.py"
    if not tool.is_file():
        pytest.skip(f"{tool} not found")
    out = tmp_path_factory.mktemp("composite")
    subprocess.run([sys.executable, str(tool), str(shared_data / "video"), str(out)],
                   check=True, capture_output=True, timeout=300)
    return out
