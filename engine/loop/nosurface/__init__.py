"""The no-surface backend: the engine loop in real time without a window or a GL context.

Nothing is drawn: each frame the engine's systems run (animation, skeleton, then the systems
added, such as `engine.vmc.VmcSystem`, which sends the pose as VMC) and the frame goes nowhere
else. `stream` drives any `AnimationSource` this way at its own rate: a clip's frame k at k / fps
seconds after the start (once, or looping), a live source (`engine.sources.live.LiveSource`, the
tracker) without end, its newest pose each 1 / fps, until Ctrl-C. `snhc stream` is this loop
with a `VmcSystem`:

    sender = VmcSender("127.0.0.1", 39539)
    sent = stream(BapFileSource("walk.bap"), body, systems=[VmcSystem(sender)], loop=False)
"""

from __future__ import annotations

import threading
from collections.abc import Sequence
from typing import TYPE_CHECKING

from snhc.engine.ecs import System
from snhc.engine.loop.base import Backend, Frame, Timer, run
from snhc.engine.loop.timers import RealTime

if TYPE_CHECKING:
    from snhc.content.model import Body
    from snhc.engine.sources.base import AnimationSource


class NoSurfaceBackend(Backend):
    """No renderer, nothing to show: it counts the frames the loop ran, and closes when `stop`
    is set (from any thread: the end of a live session)."""

    def __init__(self, stop: threading.Event | None = None) -> None:
        self.frames = 0
        self.stop = stop

    @property
    def closing(self) -> bool:
        if self.stop is not None and self.stop.is_set():
            self.reason = "stopped"
            return True
        return False

    def present(self, frame: Frame) -> None:
        self.frames += 1


def stream(source: AnimationSource, body: Body, *, systems: Sequence[System],
           loop: bool = False, stop: threading.Event | None = None,
           timer: Timer | None = None) -> int:
    """Play `source` on `body` in real time at the source's frame rate, running `systems`
    after the built-in ones each frame, until a clip ends (never with `loop`, nor for a live
    source) or `stop` is set (Ctrl-C stops it too); returns the frames run. `timer` paces it
    otherwise (`LiveTimer`: at a live stream's own pushes)."""
    from snhc.engine.engine import Engine

    engine = Engine()  # no renderer: no GL context, no camera
    engine.world.systems.extend(systems)
    engine.add_character(body, source, loop=loop)
    backend = NoSurfaceBackend(stop)
    run(engine, backend, timer or RealTime(engine.fps, engine.frames, loop=loop))
    return backend.frames


class StreamThread:
    """`stream` in a thread of its own beside another loop (a window), or in the caller's
    (`run`); `close` stops it. `error` holds what ended it early (a VMC send that failed)."""

    def __init__(self, source: AnimationSource, body: Body, *, systems: Sequence[System],
                 timer: Timer | None = None) -> None:
        self.source, self.body, self.systems, self.timer = source, body, systems, timer
        self.stop = threading.Event()
        self.frames = 0
        self.error: BaseException | None = None
        self._thread: threading.Thread | None = None

    def run(self) -> str:
        """Stream here until the source ends, `stop` or Ctrl-C; returns why it stopped."""
        try:
            self.frames = stream(self.source, self.body, systems=self.systems, stop=self.stop,
                                 timer=self.timer)
        except KeyboardInterrupt:
            return "Ctrl-C"
        except Exception as exc:  # said by the caller, after the other loop ended
            self.error = exc
            return "failed"
        return "stopped" if self.stop.is_set() else "the input ended"

    def start(self) -> None:
        self._thread = threading.Thread(target=self.run, name="snhc-stream", daemon=True)
        self._thread.start()

    def close(self, timeout: float = 10.0) -> None:
        self.stop.set()
        if self._thread is not None:
            self._thread.join(timeout)


__all__ = ["NoSurfaceBackend", "StreamThread", "stream"]
