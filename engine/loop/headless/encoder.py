"""Encoding on its own thread, so that it overlaps the drawing of the next frames.

pillow's PNG (zlib) and GIF encoders and the pipe to ffmpeg release the GIL, so a frame can be
encoded while the main thread updates the scene and llvmpipe draws the next one. At most
`depth` frames wait in between (bounded memory: 3 x 0.9 MB at 640x480). A failure in the
thread (a full disk) is raised in the caller at its next `put` or at `join`.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable

import numpy as np

Write = Callable[[int, np.ndarray], None]


class Encoder:
    """Calls `write(k, rgb)` for each `put(k, rgb)`, in order, on a thread of its own."""

    def __init__(self, write: Write, depth: int = 3) -> None:
        self._write = write
        self._queue: queue.Queue[tuple[int, np.ndarray] | None] = queue.Queue(maxsize=depth)
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="snhc-encoder", daemon=True)
        self._thread.start()

    def put(self, k: int, rgb: np.ndarray) -> None:
        """Hand frame `k` over (waits while `depth` frames are waiting already)."""
        self._raise()
        self._queue.put((k, rgb))

    def join(self) -> None:
        """Wait until every frame is written; raise what failed in the thread."""
        self._stop()
        self._raise()

    def stop(self) -> None:
        """End the thread after what it is writing, dropping the frames that wait (a failed or
        interrupted run: the writer is aborted next)."""
        while True:
            try:
                self._queue.get_nowait()
            except queue.Empty:
                break
        self._stop()

    def _stop(self) -> None:
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()

    def _raise(self) -> None:
        if self._error is not None:
            error, self._error = self._error, None
            raise error

    def _run(self) -> None:
        while (item := self._queue.get()) is not None:
            if self._error is None:  # after a failure, frames are taken but not written
                try:
                    self._write(*item)
                except BaseException as exc:  # noqa: BLE001 - handed to the caller
                    self._error = exc
