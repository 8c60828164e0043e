"""The real-time player: the engine driven by a clock, keys that control it, a status line.

The window backend (`snhc.engine.loop.window`) calls `Player.on_key(name)` for each key press,
named as in `KEYS` (the glfw codes are mapped in `snhc.engine.loop.window.keys`); the engine
loop's `DisplayTimer` calls `Player.tick()` once per displayed frame, and the window draws
`Player.status()` over it. `Player.frame()` is the three at once (tick, update, status).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING

from snhc.engine.clock import Clock
from snhc.engine.engine import Engine

if TYPE_CHECKING:
    from snhc.engine.soundtrack import Soundtrack


def status_line(name: str, clock: Clock, display_fps: float, first: int = 0) -> str:
    """The on-screen line: file, frame, time, speed, fps and the clock's state ("skipped N":
    clip frames that passed between two draws, when the window draws slower than the clip's
    rate). Frames carry the file's own numbers (`first`: its first frame's), as `snhc render
    --frames` and the PNG names do: "frame 12/59" for a file counting from 0, "frame 651 of
    639-697" else. A live scene has no frames: its time and the window's rate."""
    if clock.frames is None:  # live: no frames to count, and no clip frames to skip
        return f"{name}  {clock.time:.1f}s  window {display_fps:.0f} fps"
    if first == 0:
        frames = f"frame {clock.frame}/{clock.frames}"
    else:
        frames = f"frame {first + clock.frame} of {first}-{first + clock.frames - 1}"
    state = " paused" if clock.paused else ""
    state += " loop" if clock.loop else ""
    state += f" skipped {clock.dropped}" if clock.dropped else ""  # frames between draws
    return (f"{name}  {frames}  {clock.time:.2f}s  "
            f"{clock.speed:g}x  {display_fps:.0f} fps{state}")


# key name -> what it does to the clock (Esc and N act on the player and the sources)
KEYS: dict[str, Callable[[Clock], None]] = {
    "space": Clock.toggle_pause,
    "right": lambda c: c.step(1),
    "left": lambda c: c.step(-1),
    "]": Clock.faster,
    "[": Clock.slower,
    "home": Clock.restart,
    "l": lambda c: c.set_loop(not c.loop),
}


class Player:
    """The real-time loop: one clock tick, one scene update and one status line per display frame.

    `running` turns False on Esc (`quit_reason` "escape"). A `soundtrack` follows the clock
    (state, speed, position) once per frame. `first` is the file's number of frame 0 (the
    status line shows the file's own numbers).
    """

    def __init__(self, engine: Engine, clock: Clock, name: str,
                 now: Callable[[], float] = time.perf_counter,
                 soundtrack: Soundtrack | None = None, first: int = 0) -> None:
        self.engine = engine
        self.first = first
        self.clock = clock
        self.name = name
        self.soundtrack = soundtrack
        self.running = True
        self.quit_reason = ""
        self._now = now
        self._fps = 0.0
        self._last: float | None = None

    def on_key(self, key: str) -> None:
        if key == "escape":
            self.running = False
            self.quit_reason = "escape"
        elif key == "n":  # neutral: a live source (the tracker) takes the next frames as rest
            self.engine.recalibrate()
        elif key == "b":  # background: the live tracker learns the empty scene again
            self.engine.relearn()
        elif key in KEYS:
            KEYS[key](self.clock)

    def tick(self) -> float:
        """One display frame: tick the clock (the soundtrack follows it), measure the display
        rate; returns the scene time to show."""
        tick = self.clock.tick()
        if self.soundtrack is not None:
            self.soundtrack.follow(self.clock)
        wall = self._now()
        if self._last is not None and wall > self._last:
            inst = 1.0 / (wall - self._last)
            self._fps = inst if self._fps == 0 else 0.9 * self._fps + 0.1 * inst
        self._last = wall
        return tick.time

    def status(self) -> str:
        """The status line to draw over the frame: the clock's, then the sources' own."""
        line = status_line(self.name, self.clock, self._fps, self.first)
        extra = self.engine.status()  # what a live source needs and sees
        return f"{line}  {extra}" if extra else line

    def frame(self) -> str:
        """Advance and draw one display frame; returns the status line to draw over it."""
        self.engine.update(self.tick())
        return self.status()
