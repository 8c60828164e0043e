"""Playing a scene in a glfw window: build it, frame it, run the display loop until Esc.

Only the window's GLX context is created here, never EGL in the same process (see
docs/platform.md). Keys reach the `Player` by name (`snhc.engine.render.keys`).
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from snhc.content.errors import NoContextError, NoDisplayError
from snhc.engine.ecs import System
from snhc.engine.engine import Engine
from snhc.engine.framing import box
from snhc.engine.headless import first_frame_number
from snhc.engine.player import Player
from snhc.engine.sources.base import AnimationSource

if TYPE_CHECKING:
    from snhc.content.model import Body
    from snhc.engine.render.window import Window

NO_DISPLAY = ("no display to open a window on ($DISPLAY is not set); render to a file instead: "
              "snhc render FILE.bap --out out/clip.mp4")


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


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
    audio: str | Path | None = None,
    systems: Sequence[System] = (),
) -> Player:
    """Play `source` on `body` in a glfw window until Esc or close; returns the player.

    The player's `quit_reason` says why it stopped ("escape", "window closed", "time limit") and
    its clock where.

    `screenshot` saves the drawn frame number `screenshot_frame` (status line included) as a
    PNG; `quit_after` stops after that many wall seconds. Both are test hooks. `report` prints
    what the body does with the BAPs (driven, folded, dropped) first. `also` adds more
    characters beside the first, each a (source, start time in seconds). `audio` is a sound
    file played in step with the clock (`snhc.engine.soundtrack`; silent without a device).
    `systems` run after the built-in ones each frame (`snhc.engine.vmc.VmcSystem` sends VMC).
    """
    from snhc.engine.render.keys import key_name
    from snhc.engine.render.window import Window, refresh_rate

    if not has_display():
        raise NoDisplayError(NO_DISPLAY)
    soundtrack = None
    if audio is not None:
        from snhc.engine.soundtrack import open_soundtrack

        soundtrack = open_soundtrack(audio)  # a bad file fails before the window opens
    try:
        win = Window(size, f"snhc play - {source.name}")
    except (NoDisplayError, NoContextError) as exc:
        if soundtrack is not None:
            soundtrack.close()
        raise type(exc)(f"{exc}; to render to a file instead: snhc render FILE.bap --out "
                        "out/clip.mp4") from exc
    engine = Engine(win.renderer)
    engine.world.systems.extend(systems)
    try:
        engine.add_lineup(body, [(source, 0.0), *also])
        if report:
            print("\n".join(engine.report()), flush=True)
        points = engine.view_points()
        engine.set_camera(win.frame(box(points), camera, points=points))
        refresh = refresh_rate()
        clock = engine.make_clock(speed=speed, loop=loop, display_fps=refresh)
        player = Player(engine, clock, source.name, soundtrack=soundtrack,
                        first=first_frame_number(engine))

        def on_key(key: int, action: int, mods: int) -> None:
            name = key_name(key, action)
            if name is not None:
                player.on_key(name)

        win.on_key = on_key
        engine.start()
        clock.restart()  # start-up time is not animation time
        _run_loop(win, player, 1.0 / (refresh or 60.0), screenshot, screenshot_frame, quit_after)
        player.quit_reason = player.quit_reason or "window closed"
        return player
    finally:
        if soundtrack is not None:
            soundtrack.close()
        engine.close()
        win.close()


def _run_loop(win: Window, player: Player, period: float, screenshot: Path | None,
              screenshot_frame: int, quit_after: float | None) -> None:
    """Poll, tick, draw, swap until Esc or close; never faster than one frame per `period`
    (Xvfb has no vsync to hold the loop back)."""
    started, drawn = time.perf_counter(), 0
    while player.running and not win.should_close:
        began = time.perf_counter()
        win.poll()
        win.renderer.draw_text(player.frame(), (8, 8))
        drawn += 1
        if screenshot is not None and drawn == screenshot_frame:
            _save_png(win.screenshot(), screenshot)
        win.swap()
        spare = period - (time.perf_counter() - began)
        if spare > 0.001:
            time.sleep(spare)
        if quit_after is not None and time.perf_counter() - started > quit_after:
            player.quit_reason = "time limit"
            return


def _save_png(rgb: np.ndarray, path: Path) -> None:
    from PIL import Image

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".part.png")
    Image.fromarray(rgb).save(tmp)
    tmp.replace(path)  # whoever waits for the file never sees half of it
