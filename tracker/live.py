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
from collections import deque
from pathlib import Path
from typing import TYPE_CHECKING

from snhc.engine.sources.live import LiveSource
from snhc.tracker import extra

if TYPE_CHECKING:
    from snhc.tracker.capture import VideoSource
    from snhc.tracker.method import Choice
    from snhc.tracker.pipeline import Observation, Tracker, TrackerConfig
    from snhc.tracker.session import TrackReport


MAX_STATUSES = 200
RATE_SPAN = 2.0  # seconds over which "tracker behind" measures the rates
BEHIND = 0.1  # share of the frames dropped from which the tracker is said to be behind


def parse_spec(spec: str | int) -> str | int:
    """'0' -> camera 0; '/dev/video0' a camera by its device; anything else a video file."""
    text = str(spec).strip()
    return int(text) if text.isdigit() else text


class TrackerSource(LiveSource):
    """Head BAPs from a camera or a video, live. `error` holds why the thread stopped early;
    `status` what the tracker needs and sees (the player's status line shows it)."""

    def __init__(self, spec: str | int | VideoSource = "0", *,
                 config: TrackerConfig | None = None,
                 out: str | Path | None = None, debug_video: str | Path | None = None,
                 csv: str | Path | None = None, start_frame: int = 0,
                 realtime: bool = True, method: str = "auto", own_size: bool = False) -> None:
        extra.require("the tracker")  # one line, not a ModuleNotFoundError, without it
        from snhc.tracker.baps import head_mask
        from snhc.tracker.capture import DEFAULT_SIZE, VideoSource

        self.config = config  # None: the defaults (made in the thread: they need torch)
        size = config.size if config is not None else DEFAULT_SIZE
        if isinstance(spec, VideoSource):  # a camera the caller opened (and checked) already
            self.spec: str | int = spec.name
            self._source = spec
            spec.size = size
        else:  # fails now, in the caller, if absent; a file plays at its own rate (realtime)
            self.spec = parse_spec(spec)
            self._source = VideoSource(self.spec, size, realtime=realtime)
        self._source.skip(start_frame)
        self.input_name = self._source.name  # the camera's or the video's
        super().__init__(fps=self._source.fps, name=f"tracker: {self._source.name}",
                         channels=head_mask(nod=True))
        self.out, self.debug_video, self.csv = out, debug_video, csv
        self.method = method  # auto, background or face
        self.own_size = own_size  # analyse at the chosen method's own size (no size asked)
        self.realtime = realtime  # play a file at its own speed (False: as fast as it tracks)
        self.report: TrackReport | None = None
        self.choice: Choice | None = None
        self.error: str | None = None
        self.tracker: Tracker | None = None
        self._learning: int | None = None  # reference frames still to come while choosing
        self._looking = False  # auto: looking for a face before anything else
        self.finished: str | None = None  # why the tracking ended, when it ended by itself
        self._rates: deque[tuple[float, int, int]] = deque()  # (wall, observations, dropped)
        self._observed = 0
        self._live_from = 0  # the first frame not read ahead (`_push` measures rates from it)
        self._found: bool | None = None  # the newest observation's; None before a first find
        self._asked: set[str] = set()  # keys pressed, done by the tracking thread
        self.statuses: list[str] = []  # the status line's changes (the last MAX_STATUSES)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def status(self) -> str:
        """'learning the empty scene: step out of view - 3 s', 'person found', 'face found',
        'holding: cut by the frame' (the face method's held head: lost, cut by the frame, face
        too close), ... (ASCII: the window's font has no dash; read by the render thread,
        which only reads single attributes)."""
        if self.error:
            return self.error
        if self.finished:  # the line names the input already: "tracker: NAME  ..."
            ended = self.finished.removeprefix(f"{self._source.name}: ")
            return f"{ended} - the avatar holds its last pose"
        tracker, learning = self.tracker, self._learning
        if tracker is not None:  # the frames read ahead while choosing were learned already
            learning = getattr(tracker, "reference_needed", 0) - self._source.held
        if learning is not None and learning > 0:
            first = "no face in view: " if self.method == "auto" and tracker is None else ""
            return (f"{first}learning the empty scene, stay out of view - "
                    f"{math.ceil(learning / self.fps)} s")
        if tracker is None:
            return "looking for your face" if self._looking else "starting"
        status = getattr(tracker, "status", None)  # the face method says what it sees
        if status is None:
            found = self._found
            status = "scene learned: come into view" if found is None else (
                "person found" if found else "person lost: come back into view")
        behind = self.behind
        return f"{status}  {behind}" if behind else str(status)

    @property
    def behind(self) -> str:
        """'tracker behind: 12 of 30 frames a second' while more than a tenth of the frames
        of the last RATE_SPAN seconds were dropped (the tracker slower than the camera, or
        than the video standing in for it); '' otherwise."""
        rates = self._rates
        if len(rates) < 2:
            return ""
        (t0, n0, d0), (t1, n1, d1) = rates[0], rates[-1]
        if t1 - t0 < RATE_SPAN / 2 or d1 - d0 <= BEHIND * (n1 - n0 + d1 - d0):
            return ""
        return f"tracker behind: {(n1 - n0) / (t1 - t0):.0f} of {self.fps:.0f} frames a second"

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

        from snhc.tracker.method import choose_method, face_first, make_tracker, sized_for
        from snhc.tracker.pipeline import TrackerConfig
        from snhc.tracker.session import run_tracking

        torch.set_num_threads(1)  # leave the other cores to the render loop
        try:
            config = self.config = self.config or TrackerConfig()
            if self.method == "auto":  # a person already seated is tracked at once
                self._looking = True
                self._note()
                self.choice = face_first(self._source, config)
                self._looking = False
            if self.choice is None:
                if self.method != "face":
                    self._learn_reference(config.reference_frames)
                if self._stop.is_set():
                    return
                self.choice = choose_method(self._source, config, self.method)
            config = self.config = sized_for(self.choice, config, self._source, self.own_size)
            self.tracker = make_tracker(self.choice, config)
            self._learning, self._asked = None, set()
            # The frames read ahead while choosing are tracked in a burst, and the camera's
            # frames of that time are dropped once when it catches up: neither is the
            # tracker's rate, so `behind` measures from the first frame read after them.
            self._live_from = self._source.index
            self.report = run_tracking(self._source, self.tracker, out=self.out,
                                       debug_video=self.debug_video, csv=self.csv,
                                       on_observation=self._push,
                                       realtime=True, batch=1, stop=self._stop,
                                       progress=lambda n: self._note())
            self.error = self.report.problem()
            if not self.report.stopped:
                self.finished = self.report.ended or "tracking ended"
                self._note()
        except Exception as exc:  # the thread must say why it died, never take the app down
            self.error = f"tracker stopped: {exc}"
        finally:
            self._source.close()
            with self._pushed:  # a timer waiting for the next frame learns there is none
                self._pushed.notify_all()

    def _learn_reference(self, n: int) -> None:
        """Read the reference phase (held for the method's choice) at the source's pace (a
        file standing in for a camera keeps its own), counting down for the status line."""
        for k in range(1, n + 1):
            self._learning = n - k + 1
            self._note()
            if self._stop.is_set() or self._source.peek(k) < k:
                return

    @property
    def ended(self) -> bool:
        """The tracking thread has ended (the input ended, or it stopped): no more pushes."""
        return self._thread is not None and not self._thread.is_alive()

    def _push(self, obs: Observation) -> None:
        now = time.perf_counter()  # the tracker has just measured this frame
        self._observed += 1
        if obs.frame >= self._live_from:
            self._rates.append((now, self._observed, self._source.dropped))
            while now - self._rates[0][0] > RATE_SPAN:
                self._rates.popleft()
        if obs.found or self._found is not None:
            self._found = obs.found
        if self._asked:
            self._do_asked()
        self._note()
        if obs.found and obs.values is not None:
            stamps = None
            if self.latency is not None:
                captured = self._source.captured_at(obs.frame)
                stamps = {"measured": now} if captured is None else {"capture": captured,
                                                                       "measured": now}
            self.push(obs.frame, obs.values, obs.mask, stamps)

    def _note(self) -> None:
        status, behind, _ = self.status.partition("  tracker behind: ")
        text = status + ("  tracker behind" if behind else "")  # the rates vary: not kept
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
