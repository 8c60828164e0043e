"""The one engine loop, and what a backend and a timer must implement to be driven by it.

    run(engine, backend, timer)

Each turn: the backend polls its events (a window's keys and mouse), the timer says which frame
comes next and which scene time it shows (waiting until it is due), the engine updates the scene
at that time (animation, skeleton, then render and any added system such as VMC), and the
backend presents it: a window swaps it onto the screen, the file backend reads it back into a
video, the no-surface backend has nothing to show (its systems did the work). The loop ends when
the timer has no more frames (a clip's end, Esc) or the backend closes (the window's close
button, a time limit); `run` returns why.

Anchor: moderngl-window's `BaseWindow` (one folder per backend, a base class that says what a
backend implements) and its timers. The backends are `engine.loop.window`,
`engine.loop.headless` and `engine.loop.nosurface`; the timers are in `engine.loop.timers`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from snhc.engine.engine import Engine
    from snhc.engine.render.renderer import Renderer


@dataclass(frozen=True)
class Frame:
    """One turn of the loop: `index` counts the frames of the run (for a timer of scene frames,
    the scene's frame position k), `time` is the scene time shown, seconds."""

    index: int
    time: float


class Timer(ABC):
    """When the loop's frames come, and which scene time each shows."""

    reason = "end"  # why `next_frame` returned None

    def start(self) -> None:  # noqa: B027 (a hook: a no-op unless overridden)
        """Called once, right before the first frame (start-up is not animation time)."""

    @abstractmethod
    def next_frame(self) -> Frame | None:
        """The next frame, once it is due; None when the run is over."""


class Backend(ABC):
    """Where the loop's frames go. A backend with a `renderer` is framed by the one rule,
    `Engine.frame_camera` (every character kept in view over the whole scene, the floor under
    all of them), unless its scene already has a camera; one without (`renderer` None) draws
    nothing and needs none."""

    renderer: Renderer | None = None
    camera = "front"  # the preset `attach` frames with
    view = "body"  # what it keeps in view: every character over the scene, or "head"
    reason = ""  # why `closing` became True

    def attach(self, engine: Engine) -> None:
        """Before the first frame: frame the scene for this backend's renderer."""
        if self.renderer is not None and engine.camera is None:
            w, h = self.renderer.size
            engine.frame_camera(self.camera, aspect=w / max(h, 1), view=self.view)

    @property
    def closing(self) -> bool:
        """True when the backend wants the run to end (set `reason`)."""
        return False

    def poll(self) -> None:  # noqa: B027 (a hook: a no-op unless overridden)
        """Take in events (a window's keys and mouse)."""

    @abstractmethod
    def present(self, frame: Frame) -> None:
        """Show, write or send the frame the engine has just updated."""

    def finish(self) -> None:  # noqa: B027 (a hook: a no-op unless overridden)
        """The run ended without an error: complete what it made (put an output in place)."""

    def close(self) -> None:  # noqa: B027 (a hook: a no-op unless overridden)
        """Always, last: release what the backend holds (drop an output not finished)."""


def run(engine: Engine, backend: Backend, timer: Timer) -> str:
    """Drive `engine` through `backend` at the times `timer` gives until one of them ends the
    run; returns why ('end', 'escape', 'window closed', 'time limit'). The engine's sources are
    started first and closed last, the backend closed last of all, on any exit (Ctrl-C too);
    the backend's `finish` runs only when the loop ended without an exception."""
    try:
        backend.attach(engine)
        engine.start()
        timer.start()
        while True:
            backend.poll()
            if backend.closing:
                reason = backend.reason
                break
            frame = timer.next_frame()
            if frame is None:
                reason = timer.reason
                break
            engine.update(frame.time)
            backend.present(frame)
        backend.finish()
        return reason
    finally:
        try:
            engine.close()
        finally:
            backend.close()
