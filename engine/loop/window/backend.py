"""The window backend: the scene drawn into a glfw window's back buffer and swapped onto the
screen, keys to the `Player`, the mouse to the camera; `play_window` plays a scene in it.

Only the window's GLX context is created here, never EGL in the same process (Mesa's EGL and
GLX share per-thread dispatch state: see docs/platform.md). Keys reach the `Player` by name
(`keys.py`).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from snhc.content.errors import NoContextError, NoDisplayError
from snhc.engine.ecs import System
from snhc.engine.engine import Engine
from snhc.engine.loop.base import Backend, Frame, run
from snhc.engine.player import Player
from snhc.engine.sources.base import AnimationSource

if TYPE_CHECKING:
    from snhc.content.model import Body
    from snhc.engine.loop.window.glfw_window import Window
    from snhc.engine.soundtrack import Soundtrack

NO_DISPLAY = ("no display to open a window on ($DISPLAY is not set); render to a file instead: "
              "snhc render FILE.bap --out out/clip.mp4")


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class WindowBackend(Backend):
    """A glfw window (GL 3.3 core) of `size`: `present` draws the `overlay` line (the status
    line) over the frame and swaps; the mouse moves the scene's camera. Test hooks:
    `screenshot` saves drawn frame number `screenshot_frame` (the line included) as a PNG,
    `quit_after` closes after that many wall seconds."""

    def __init__(self, size: tuple[int, int], title: str, *, camera: str = "front",
                 screenshot: Path | None = None, screenshot_frame: int = 10,
                 quit_after: float | None = None, view: str = "body") -> None:
        from snhc.engine.loop.window.glfw_window import Window

        if not has_display():
            raise NoDisplayError(NO_DISPLAY)
        self.window: Window = Window(size, title)
        self.renderer = self.window.renderer
        self.camera = camera
        self.view = view
        self.overlay: Callable[[], str] | None = None
        self.screenshot, self.screenshot_frame = screenshot, screenshot_frame
        self.quit_after = quit_after
        self.drawn = 0
        self.engine: Engine | None = None
        self._started: float | None = None

    def attach(self, engine: Engine) -> None:
        super().attach(engine)  # the one framing rule, at the window's aspect
        self.window.camera = engine.camera  # the mouse moves the scene's camera
        self.engine = engine

    def on_key(self, handler: Callable[[str], None]) -> None:
        """Send each key the player knows (by name) to `handler`."""
        from snhc.engine.loop.window.keys import key_name

        def on_key(key: int, action: int, mods: int) -> None:
            name = key_name(key, action)
            if name is not None:
                handler(name)

        self.window.on_key = on_key

    @property
    def closing(self) -> bool:
        if self.window.should_close:
            self.reason = "window closed"
            return True
        if (self.quit_after is not None and self._started is not None
                and time.perf_counter() - self._started > self.quit_after):
            self.reason = "time limit"
            return True
        return False

    def poll(self) -> None:
        if self._started is None:
            self._started = time.perf_counter()
        self.window.poll()

    def present(self, frame: Frame) -> None:
        if self.overlay is not None:
            self.window.renderer.draw_text(self.overlay(), (8, 8))
        self.drawn += 1
        engine = self.engine
        if engine is not None:
            engine.mark("drawn")  # a live pose's latency (engine/latency.py), when asked for
        if self.screenshot is not None and self.drawn == self.screenshot_frame:
            save_png(self.window.screenshot(), self.screenshot)
        self.window.swap()
        if engine is not None:
            engine.mark("swapped")

    def close(self) -> None:
        self.window.close()


def play_window(
    source: AnimationSource,
    body: Body,
    *,
    size: tuple[int, int] = (960, 720),
    camera: str = "front",
    speed: float = 1.0,
    loop: bool = False,
    screenshot: Path | None = None,
    screenshot_frame: int = 10,
    quit_after: float | None = None,
    report: bool = True,
    also: Sequence[tuple[AnimationSource, float]] = (),
    soundtrack: Soundtrack | None = None,
    systems: Sequence[System] = (),
    view: str = "body",
) -> Player:
    """Play `source` on `body` in a glfw window until Esc or close; returns the player.

    The player's `quit_reason` says why it stopped ("escape", "window closed", "time limit") and
    its clock where.

    `screenshot` saves the drawn frame number `screenshot_frame` (status line included) as a
    PNG; `quit_after` stops after that many wall seconds. Both are test hooks. `report` prints
    what the body does with the BAPs (driven, folded, dropped) first. `also` adds more
    characters beside the first, each a (source, start time in seconds). `soundtrack` (from
    `snhc.engine.soundtrack.open_soundtrack`) plays in step with the clock, and is closed here.
    `systems` run after the built-in ones each frame (`snhc.engine.vmc.VmcSystem` sends VMC).
    `view` "head" frames the first character's head and shoulders (`Engine.frame_camera`).
    """
    from snhc.engine.headless import first_frame_number
    from snhc.engine.loop.timers import DisplayTimer
    from snhc.engine.loop.window.glfw_window import refresh_rate

    try:
        if not has_display():
            raise NoDisplayError(NO_DISPLAY)
        try:
            backend = WindowBackend(size, f"snhc play - {source.name}", camera=camera,
                                    screenshot=screenshot, screenshot_frame=screenshot_frame,
                                    quit_after=quit_after, view=view)
        except (NoDisplayError, NoContextError) as exc:
            raise type(exc)(f"{exc}; to render to a file instead: snhc render FILE.bap --out "
                            "out/clip.mp4") from exc
        try:
            engine = Engine(backend.renderer)
            engine.world.systems.extend(systems)
            engine.add_lineup(body, [(source, 0.0), *also])
            if report:
                print("\n".join(engine.report()), flush=True)
            refresh = refresh_rate()
            clock = engine.make_clock(speed=speed, loop=loop, display_fps=refresh)
            player = Player(engine, clock, source.name, soundtrack=soundtrack,
                            first=first_frame_number(engine))
        except BaseException:
            backend.close()
            raise
        backend.on_key(player.on_key)
        backend.overlay = player.status
        timer = DisplayTimer(player, refresh or 60.0, live=engine.live_source())
        reason = run(engine, backend, timer)
        player.quit_reason = player.quit_reason or reason
        return player
    finally:
        if soundtrack is not None:
            soundtrack.close()


def save_png(rgb, path: Path) -> None:
    """`rgb` as a PNG at `path`, staged: whoever waits for the file never sees half of it."""
    from PIL import Image

    from snhc.content.outputs import staged_files

    with staged_files(path) as (tmp,):
        Image.fromarray(rgb).save(tmp, format="PNG")
