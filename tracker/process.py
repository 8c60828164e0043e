"""The tracker in a process of its own, for the live window: `TrackerProcess`.

In one process the tracker thread, the VMC stream and the window share one interpreter, and
moderngl holds it (the GIL) through every GL call, the vertex work of a software rasterizer
included: measured on this machine, beside a drawing window the tracker kept 10.5 poses a
second against 18.9 without it, and each VMC packet left about 10 ms after its pose (in a
process of its own: 6-9 ms, 24-29 poses a second; docs/tracker.md). So `snhc track --play` runs the
tracker, and the VMC stream beside it (`--vmc`), in a child process: they keep the camera's
rate whatever the window does, and the window gets each pose over a pipe into its own
newest-frame mailbox: read by the window's thread itself when it waits for the next pose or
looks for the newest (no thread of ours waiting for the interpreter to move a pose).

`TrackerProcess` is a `LiveSource` with what the command reads of a `TrackerSource` (status,
statuses, choice, report, error, pushed, the N and B keys), forwarded by the child:

    child -> parent   ("pose", frame_number, values, mask, stamps)   each tracked frame
                      ("status", text)                                when it changes
                      ("done", results)                               at the end
    parent -> child   ("neutral",) | ("background",) | ("stop",)

The child is started with `spawn` (a fresh interpreter: nothing of the parent's GL or threads
is copied); it opens the input itself. `time.perf_counter` is the system's monotonic clock, so
the child's latency stamps (capture, measured, vmc) compare with the parent's.
"""

from __future__ import annotations

import multiprocessing as mp
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from snhc.engine.sources.live import LiveFrame, LiveSource
from snhc.tracker import extra
from snhc.tracker.live import TrackerSource

if TYPE_CHECKING:
    from multiprocessing.connection import Connection

    from snhc.tracker.method import Choice
    from snhc.tracker.session import TrackReport

POLL = 0.05  # seconds the child waits for a key between looks at its tracker


@dataclass
class LiveOptions:
    """What the child needs: the tracker's arguments, and the VMC stream's (target None: no
    stream) with the body and the clip played under the head."""

    tracker: dict[str, Any]
    vmc: str | None = None
    body: str | None = None
    body_clip: str | None = None  # None: no clip under the head in the VMC stream
    latency: bool = False  # stamp each frame (engine/latency.py)


@dataclass
class Results:
    """What the child says at its end."""

    choice: Choice | None = None
    report: TrackReport | None = None
    error: str | None = None
    statuses: list[str] = field(default_factory=list)
    vmc_sent: int = 0
    vmc_error: str | None = None
    dropped: int = 0
    vmc_stamps: dict[int, float] = field(default_factory=dict)  # serial -> packet sent


class TrackerProcess(LiveSource):
    """A `TrackerSource` in a child process (see the module docstring)."""

    def __init__(self, spec: str | int, options: LiveOptions) -> None:
        extra.require("the tracker")
        from snhc.tracker.baps import head_mask
        from snhc.tracker.capture import VideoSource

        probe = VideoSource(spec)  # the input's rate and name, and a missing one said now
        fps, self.input_name = probe.fps, probe.name
        probe.close()  # the child opens it for itself
        super().__init__(fps=fps, name=f"tracker: {self.input_name}",
                         channels=head_mask(nod=True))
        self.mailbox_stage = "piped"  # the child's push is the "mailbox" stage
        self.spec, self.options = spec, options
        self.results = Results()
        self._status = "starting"
        self._conn: Connection | None = None
        self._child: Any = None
        self._done = False  # the child's results are in (or it died)
        self._reading = threading.Lock()  # one reader of the pipe at a time

    # -- what the command reads ----------------------------------------------------------
    @property
    def status(self) -> str:
        self._drain(0.0)
        return self._status

    @property
    def statuses(self) -> list[str]:
        return self.results.statuses

    @property
    def choice(self) -> Choice | None:
        return self.results.choice

    @property
    def report(self) -> TrackReport | None:
        return self.results.report

    @property
    def error(self) -> str | None:
        return self.results.error

    @property
    def ended(self) -> bool:
        self._drain(0.0)
        return self._done

    # -- the mailbox, filled from the pipe by whoever reads it ---------------------------
    def newest(self) -> LiveFrame | None:
        """The newest pose, after taking in what the pipe holds (never waiting)."""
        self._drain(0.0)
        return super().newest()

    def wait_newer(self, serial: int, timeout: float) -> LiveFrame | None:
        """Wait on the pipe itself, in the caller's thread: a pose is in the window's mailbox
        the moment it arrives, with no thread of ours needing the interpreter to move it (the
        window's GL calls hold it)."""
        deadline = time.perf_counter() + timeout
        while True:
            frame = self._newest
            if (frame is not None and frame.serial > serial) or self._done:
                break
            left = deadline - time.perf_counter()
            if left <= 0 or not self._drain(left):
                break
        frame = self._newest
        return frame if frame is not None and frame.serial > serial else None

    def _drain(self, timeout: float) -> bool:
        """Take in every message the pipe holds, waiting up to `timeout` for the first; False
        when nothing came (or another thread is reading it)."""
        conn = self._conn
        if conn is None or self._done or not self._reading.acquire(blocking=False):
            return False
        got = False
        try:
            while conn.poll(timeout):
                timeout, got = 0.0, True
                self._take(conn.recv())
                if self._done:
                    break
        except (EOFError, OSError):  # the child died without a word
            self._done = True
            if self.results.error is None and self.results.report is None:
                self.results.error = self._status = "the tracker's process ended unexpectedly"
        finally:
            self._reading.release()
        return got

    def _take(self, message: tuple) -> None:
        if message[0] == "pose":
            _, number, values, mask, stamps = message
            self.push(number, values, mask, stamps)
        elif message[0] == "status":
            self._status = message[1]
        elif message[0] == "done":
            self._finish(message[1])

    # -- the source hooks ----------------------------------------------------------------
    def start(self) -> None:
        if self._child is not None:
            return
        context = mp.get_context("spawn")
        ours, theirs = context.Pipe()
        self._child = context.Process(target=serve, args=(theirs, self.spec, self.options),
                                      name="snhc-tracker", daemon=True)
        self._child.start()
        theirs.close()
        self._conn = ours

    def recalibrate(self) -> None:
        self._send(("neutral",))

    def relearn(self) -> None:
        self._send(("background",))

    def close(self) -> None:
        """Stop the child and take in what it says last (its results)."""
        self._send(("stop",))
        deadline = time.perf_counter() + 30
        while self._conn is not None and not self._done and time.perf_counter() < deadline:
            self._drain(0.5)
        if self._child is not None:
            self._child.join(10)
            if self._child.is_alive():
                self._child.terminate()

    def _send(self, message: tuple) -> None:
        if self._conn is not None and not self._done:
            try:
                self._conn.send(message)
            except (OSError, ValueError):  # the child has ended
                pass

    def _finish(self, results: Results) -> None:
        self.results = results
        self._done = True
        self._status = results.statuses[-1] if results.statuses else self._status
        log = self.latency
        if log is not None:  # the child's VMC packets, by the same serials as the pushes
            for serial, at in results.vmc_stamps.items():
                log.record(serial, "vmc", at)


def serve(conn: Connection, spec: str | int, options: LiveOptions) -> None:
    """The child: the tracker (and the VMC stream) until its input ends or "stop"."""
    import sys

    sys.setswitchinterval(0.0005)  # the VMC thread woken by a pose runs within 0.5 ms
    from snhc.engine.latency import LatencyLog

    send_lock = threading.Lock()  # the tracker thread and this one both send

    def send(message: tuple) -> None:
        with send_lock:
            conn.send(message)

    try:
        source = _Forwarding(send, spec, **options.tracker)
    except Exception as exc:  # the input gone since the parent looked: said, not a traceback
        conn.send(("done", Results(error=str(exc), statuses=[str(exc)])))
        return
    if options.latency:
        source.latency = LatencyLog()
    results = Results()
    stream = sender = None
    try:
        stream, sender = _vmc(source, options)
        source.start()
        if stream is not None:
            stream.start()
        shown = ""
        while not source.ended:
            if conn.poll(POLL):
                key = conn.recv()[0]
                if key == "stop":
                    break
                {"neutral": source.recalibrate, "background": source.relearn}[key]()
            if (text := source.status) != shown:
                shown = text
                send(("status", text))
    except (EOFError, OSError):  # the parent is gone
        pass
    except Exception as exc:  # the VMC stream could not be made: said, not a traceback
        results.vmc_error = str(exc)
    finally:
        source.close()
        if stream is not None:
            stream.close()
            if stream.error is not None:
                results.vmc_error = str(stream.error)
        results.choice, results.report, results.error = source.choice, source.report, (
            source.error)
        results.statuses, results.dropped = list(source.statuses), source._source.dropped
        if sender is not None:
            results.vmc_sent = sender.sent
        if source.latency is not None:
            results.vmc_stamps = {k: s["vmc"] for k, s in source.latency.frames().items()
                                  if "vmc" in s}
        try:
            send(("done", results))
        except (OSError, ValueError):
            pass


class _Forwarding(TrackerSource):
    """The child's tracker: each pose pushed into its own mailbox (its VMC stream reads it)
    and sent to the parent, with the stamps and the time it was published."""

    def __init__(self, send: Callable[[tuple], None], spec: str | int, **options: Any) -> None:
        super().__init__(spec, **options)
        self._send = send

    def push(self, frame_number: int, values: np.ndarray, mask: np.ndarray,
             stamps: Mapping[str, float] | None = None) -> None:
        published = time.perf_counter()  # before the child's own readers (VMC) can see it
        super().push(frame_number, values, mask, stamps)
        out = dict(stamps or {})
        if out:
            out["mailbox"] = published  # and now off to the window
        self._send(("pose", frame_number, values, mask, out))


def _vmc(source: LiveSource, options: LiveOptions) -> tuple[Any, Any]:
    """The VMC stream beside the tracker in the child (none without a target)."""
    if options.vmc is None:
        return None, None
    from snhc.content.load import load_body
    from snhc.engine.loop.nosurface import StreamThread
    from snhc.engine.loop.timers import LiveTimer
    from snhc.engine.mixer import layered
    from snhc.engine.sources import open_source
    from snhc.engine.vmc import VmcSender, VmcSystem, parse_target

    body = load_body(options.body)
    shown: Any = source
    if options.body_clip is not None:
        shown = layered(open_source(Path(options.body_clip), body=body), source,
                        name=source.name)
    sender = VmcSender(*parse_target(options.vmc))
    return StreamThread(shown, body, systems=[VmcSystem(sender)], timer=LiveTimer(source)), sender
