"""The tracker as a live animation source (`snhc.sources` plugin `tracker`).

`TrackerSource("0")` tracks camera 0, `TrackerSource("clip.mp4")` a file played at its own
speed. The tracking runs in its own thread and pushes head BAPs into the engine's newest-frame
mailbox (`engine.sources.live.LiveSource`): the render loop never waits for it, and frames
the engine had no time to show are superseded, not queued.

Importing this module does not import torch: the thread imports the pipeline when it starts,
so the engine can discover and list the plugin for free.
"""

from __future__ import annotations

import math
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING

from snhc.engine.sources.live import LiveSource

if TYPE_CHECKING:
    from snhc.tracker.method import Choice
    from snhc.tracker.pipeline import Observation, Tracker, TrackerConfig
    from snhc.tracker.session import TrackReport


MAX_STATUSES = 200


def parse_spec(spec: str | int) -> str | int:
    """'0' -> camera 0; anything else is a video file path."""
    text = str(spec).strip()
    return int(text) if text.isdigit() else text


class TrackerSource(LiveSource):
    """Head BAPs from a camera or a video, live. `error` holds why the thread stopped early;
    `status` what the tracker needs and sees (the player's status line shows it)."""

    def __init__(self, spec: str | int = "0", *, config: TrackerConfig | None = None,
                 out: str | Path | None = None, debug_video: str | Path | None = None,
                 csv: str | Path | None = None, start_frame: int = 0,
                 realtime: bool = True, method: str = "auto", own_size: bool = False) -> None:
        from snhc.tracker.capture import DEFAULT_SIZE, VideoSource

        self.spec = parse_spec(spec)
        self.config = config  # None: the defaults (made in the thread: they need torch)
        size = config.size if config is not None else DEFAULT_SIZE
        self._source = VideoSource(self.spec, size)  # fails now, in the caller, if absent
        self._source.skip(start_frame)
        super().__init__(fps=self._source.fps, name=f"tracker: {self._source.name}")
        self.out, self.debug_video, self.csv = out, debug_video, csv
        self.method = method  # auto, background or face
        self.own_size = own_size  # analyse at the chosen method's own size (no size asked)
        self.realtime = realtime  # play a file at its own speed (False: as fast as it tracks)
        self.report: TrackReport | None = None
        self.choice: Choice | None = None
        self.error: str | None = None
        self.tracker: Tracker | None = None
        self._learning: int | None = None  # reference frames still to come while choosing
        self._found: bool | None = None  # the newest observation's; None before a first find
        self._asked: set[str] = set()  # keys pressed, done by the tracking thread
        self.statuses: list[str] = []  # the status line's changes (the last MAX_STATUSES)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def status(self) -> str:
        """'learning the empty scene: step out of view - 3 s', 'person found', 'face found',
        ... (ASCII: the window's font has no dash; read by the render thread, which only
        reads single attributes)."""
        if self.error:
            return self.error
        tracker, learning = self.tracker, self._learning
        if tracker is not None:  # the frames read ahead while choosing were learned already
            learning = getattr(tracker, "reference_needed", 0) - self._source.held
        if learning is not None and learning > 0:
            return (f"learning the empty scene: step out of view - "
                    f"{math.ceil(learning / self.fps)} s")
        if tracker is None:
            return "starting"
        status = getattr(tracker, "status", None)  # the face method says what it sees
        if status is not None:
            return str(status)
        found = self._found
        return "looking for a person" if found is None else (
            "person found" if found else "person lost")  # None until the first find

    def start(self) -> None:
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="snhc-tracker", daemon=True)
            self._thread.start()

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=10)

    def recalibrate(self) -> None:
        """Take the next frames as the neutral head (Default Ratio and upright roll): N."""
        self._asked.add("neutral")

    def relearn(self) -> None:
        """Learn the empty scene again (the background method; B): step out of view."""
        self._asked.add("background")

    def wait(self, timeout: float | None = None) -> bool:
        """Block until the tracking thread ends (tests, the CLI); True if it has."""
        if self._thread is None:
            return True
        self._thread.join(timeout)
        return not self._thread.is_alive()

    def _run(self) -> None:
        import torch

        from snhc.tracker.method import choose_method, make_tracker, sized_for
        from snhc.tracker.pipeline import TrackerConfig
        from snhc.tracker.session import run_tracking

        torch.set_num_threads(1)  # leave the other cores to the render loop
        try:
            config = self.config = self.config or TrackerConfig()
            if self.method != "face":
                self._learn_reference(config.reference_frames)
            if self._stop.is_set():
                return
            self.choice = choose_method(self._source, config, self.method)
            if self.own_size:
                config = self.config = sized_for(self.choice, config, self._source)
            self.tracker = make_tracker(self.choice, config)
            self._learning, self._asked = None, set()
            self.report = run_tracking(self._source, self.tracker, out=self.out,
                                       debug_video=self.debug_video, csv=self.csv,
                                       on_observation=self._push,
                                       realtime=self.realtime, batch=1, stop=self._stop,
                                       progress=lambda n: self._note())
            self.error = self.report.problem()
        except Exception as exc:  # the thread must say why it died, never take the app down
            self.error = f"tracker stopped: {exc}"
        finally:
            self._source.close()

    def _learn_reference(self, n: int) -> None:
        """Read the reference phase (held for the method's choice) at the source's pace,
        counting down for the status line."""
        started = time.perf_counter()
        for k in range(1, n + 1):
            self._learning = n - k + 1
            self._note()
            if self._stop.is_set() or self._source.peek(k) < k:
                return
            ahead = k / self.fps - (time.perf_counter() - started)
            if self.realtime and not self._source.is_camera and ahead > 0:
                time.sleep(ahead)  # a file stands in for a camera: at its own speed

    def _push(self, obs: Observation) -> None:
        if obs.found or self._found is not None:
            self._found = obs.found
        if self._asked:
            self._do_asked()
        self._note()
        if obs.found and obs.values is not None:
            self.push(obs.frame, obs.values, obs.mask)

    def _note(self) -> None:
        text = self.status
        if not self.statuses or self.statuses[-1] != text:
            self.statuses.append(text)
            del self.statuses[:-MAX_STATUSES]  # a long session: bounded

    def _do_asked(self) -> None:
        """The keys' requests, in the tracking thread (between frames, never mid-batch)."""
        asked, self._asked, tracker = self._asked, set(), self.tracker
        if tracker is None:
            return
        if "background" in asked:  # the face method forgets the face and finds it again
            tracker.relearn()
            self._found = None
        elif "neutral" in asked:
            tracker.recalibrate()
