"""The tracker as a live animation source (`snhc.sources` plugin `tracker`).

`TrackerSource("0")` tracks camera 0, `TrackerSource("clip.mp4")` a file played at its own
speed. The tracking runs in its own thread and pushes head BAPs into the engine's newest-frame
mailbox (`engine.sources.live.LiveSource`): the render loop never waits for it, and frames
the engine had no time to show are superseded, not queued.

Importing this module does not import torch: the thread imports the pipeline when it starts,
so the engine can discover and list the plugin for free.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import TYPE_CHECKING

from snhc.engine.sources.live import LiveSource

if TYPE_CHECKING:
    from snhc.tracker.pipeline import Observation, Tracker, TrackerConfig
    from snhc.tracker.session import TrackReport


def parse_spec(spec: str | int) -> str | int:
    """'0' -> camera 0; anything else is a video file path."""
    text = str(spec).strip()
    return int(text) if text.isdigit() else text


class TrackerSource(LiveSource):
    """Head BAPs from a camera or a video, live. `error` holds why the thread stopped early."""

    def __init__(self, spec: str | int = "0", *, config: TrackerConfig | None = None,
                 out: str | Path | None = None, debug_video: str | Path | None = None,
                 csv: str | Path | None = None, start_frame: int = 0,
                 realtime: bool = True) -> None:
        from snhc.tracker.capture import DEFAULT_SIZE, VideoSource

        self.spec = parse_spec(spec)
        size = config.size if config is not None else DEFAULT_SIZE
        self._source = VideoSource(self.spec, size)  # fails now, in the caller, if absent
        self._source.skip(start_frame)
        super().__init__(fps=self._source.fps, name=f"tracker: {self._source.name}")
        self.config, self.out, self.debug_video, self.csv = config, out, debug_video, csv
        self.realtime = realtime  # play a file at its own speed (False: as fast as it tracks)
        self.report: TrackReport | None = None
        self.error: str | None = None
        self.tracker: Tracker | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def start(self) -> None:
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="snhc-tracker", daemon=True)
            self._thread.start()

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=10)

    def recalibrate(self) -> None:
        """Take the next frames as the neutral head (Default Ratio and upright roll)."""
        if self.tracker is not None:
            self.tracker.recalibrate(roll=True)

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the tracking thread ends (tests, the CLI); True if it has."""
        if self._thread is None:
            return True
        self._thread.join(timeout)
        return not self._thread.is_alive()

    def _run(self) -> None:
        import torch

        from snhc.tracker.pipeline import Tracker
        from snhc.tracker.session import run_tracking

        torch.set_num_threads(1)  # leave the other cores to the render loop
        self.tracker = Tracker(self.config)
        try:
            self.report = run_tracking(self._source, self.tracker, out=self.out,
                                       debug_video=self.debug_video, csv=self.csv,
                                       on_observation=self._push,
                                       realtime=self.realtime, batch=1, stop=self._stop)
            self.error = self.report.problem()
        except Exception as exc:  # the thread must say why it died, never take the app down
            self.error = f"tracker stopped: {exc}"

    def _push(self, obs: Observation) -> None:
        if obs.found and obs.values is not None:
            self.push(obs.frame, obs.values, obs.mask)
