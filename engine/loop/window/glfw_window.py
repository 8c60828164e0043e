"""A real window: glfw, OpenGL 3.3 core, a Renderer on the window's framebuffer, mouse camera.

The window owns the mouse: left-drag orbits, right-drag (or middle-drag) pans, the wheel
zooms. The app owns the keyboard: it sets `on_key(key, action, mods)` (glfw key codes; with
no handler, Escape closes the window) and drives the loop (the engine's window backend,
`backend.py`, does it through the engine loop; alone it reads):

    win = Window((960, 720), "snhc")
    mesh = win.renderer.add_body(body)
    win.frame(body.bounds())
    while not win.should_close:
        win.poll()
        win.draw([(mesh, palettes)], text="welcome.bap  frame 12  ...")
        win.swap()
    win.close()
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import glfw
import moderngl
import numpy as np

from snhc.content.errors import NoContextError, NoDisplayError, SnhcError
from snhc.engine.render.camera import Camera
from snhc.engine.render.renderer import Renderer

ORBIT_PER_PIXEL = math.pi / 400  # radians of orbit per pixel dragged
ZOOM_PER_NOTCH = 0.9  # distance factor per wheel notch toward the screen


def refresh_rate() -> float | None:
    """The primary monitor's refresh rate in Hz, if glfw knows it (call after glfw.init)."""
    monitor = glfw.get_primary_monitor()
    mode = glfw.get_video_mode(monitor) if monitor else None
    return float(mode.refresh_rate) if mode and mode.refresh_rate else None


class Window:
    def __init__(
        self,
        size: tuple[int, int] = (960, 720),
        title: str = "snhc",
        *,
        visible: bool = True,
        vsync: bool = True,
        samples: int = 0,
    ) -> None:
        """`samples` > 0 asks for a multisampled (antialiased) window framebuffer."""
        if not glfw.init():
            raise NoDisplayError("cannot open a window: glfw found no display (is DISPLAY set? "
                            "try xvfb-run, or the headless mode)")
        for hint, value in ((glfw.CONTEXT_VERSION_MAJOR, 3), (glfw.CONTEXT_VERSION_MINOR, 3),
                            (glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE),
                            (glfw.OPENGL_FORWARD_COMPAT, True), (glfw.VISIBLE, visible),
                            (glfw.RED_BITS, 8), (glfw.GREEN_BITS, 8), (glfw.BLUE_BITS, 8),
                            (glfw.DEPTH_BITS, 24), (glfw.SAMPLES, samples)):
            glfw.window_hint(hint, value)
        self._win = glfw.create_window(int(size[0]), int(size[1]), title, None, None)
        if not self._win:
            glfw.terminate()
            raise NoContextError("cannot open a window: no OpenGL 3.3 core context on this display")
        glfw.make_context_current(self._win)
        glfw.swap_interval(1 if vsync else 0)
        self.ctx = moderngl.create_context(require=330)
        self.renderer = Renderer(self.ctx, self.framebuffer_size, framebuffer=self.ctx.screen)
        self.camera: Camera | None = None
        self.on_key: Callable[[int, int, int], None] | None = None
        self.on_resize: Callable[[int, int], None] | None = None
        self.on_drop: Callable[[list[str]], None] | None = None
        self._button: int | None = None
        self._cursor: tuple[float, float] | None = None
        glfw.set_key_callback(self._win, self._key)
        glfw.set_mouse_button_callback(self._win, self._mouse_button)
        glfw.set_cursor_pos_callback(self._win, self._cursor_pos)
        glfw.set_scroll_callback(self._win, self._scroll)
        glfw.set_framebuffer_size_callback(self._win, self._framebuffer_size)
        # glfw's stub says (window, count, path); the wrapper really passes (window, paths)
        glfw.set_drop_callback(self._win, self._dropped)  # type: ignore[arg-type]

    # -- the loop ----------------------------------------------------------------------------
    @property
    def should_close(self) -> bool:
        return bool(glfw.window_should_close(self._win))

    def request_close(self) -> None:
        glfw.set_window_should_close(self._win, True)

    @property
    def framebuffer_size(self) -> tuple[int, int]:
        w, h = glfw.get_framebuffer_size(self._win)
        return int(w), int(h)

    def poll(self) -> None:
        glfw.poll_events()

    def swap(self) -> None:
        glfw.swap_buffers(self._win)

    def frame(self, bounds: np.ndarray, preset: str = "three-quarter", *,
              points: np.ndarray | None = None) -> Camera:
        """Point the camera at `bounds` (call on load), close enough to keep all of them (or
        all `points` inside them) in view: see `Camera.frame`."""
        w, h = self.framebuffer_size
        self.camera = Camera.preset(preset, bounds, w / max(h, 1), points=points)
        return self.camera

    def draw(self, items: list, text: str | None = None) -> None:
        """Render `items` with the window's camera into the back buffer, then the text line."""
        if self.camera is None:
            raise SnhcError("Window.draw before Window.frame: there is no camera yet")
        self.renderer.render(items, self.camera)
        if text:
            self.renderer.draw_text(text, (8, 8))

    def screenshot(self) -> np.ndarray:
        """The back buffer (what the next `swap` shows) as (H, W, 3) uint8, top row first."""
        img = self.renderer.read_rgb()
        _ = self.ctx.error  # reading the default framebuffer can leave an error flag
        return img

    def close(self) -> None:
        self.renderer.release()
        self.ctx.release()
        glfw.destroy_window(self._win)
        glfw.terminate()

    # -- mouse → camera (public so that tests and scripted demos can drive them) -------------
    def drag(self, dx: float, dy: float, button: int = glfw.MOUSE_BUTTON_LEFT) -> None:
        """A mouse drag of (dx, dy) window pixels, y down: orbit (left) or pan (right/middle)."""
        if self.camera is None:
            return
        if button == glfw.MOUSE_BUTTON_LEFT:
            # Grab-and-turn: dragging right turns the model right, dragging down tips it
            # toward the viewer (the eye rises).
            self.camera.orbit(-dx * ORBIT_PER_PIXEL, dy * ORBIT_PER_PIXEL)
        else:
            height = glfw.get_window_size(self._win)[1] or 1
            self.camera.pan(dx / height, -dy / height)

    def scroll(self, notches: float) -> None:
        """Wheel: positive notches (away from the user) zoom in."""
        if self.camera is not None:
            self.camera.zoom(ZOOM_PER_NOTCH ** notches)

    # -- glfw callbacks ----------------------------------------------------------------------
    def _key(self, _win, key: int, _scancode: int, action: int, mods: int) -> None:
        if self.on_key is not None:
            self.on_key(key, action, mods)
        elif key == glfw.KEY_ESCAPE and action == glfw.PRESS:
            self.request_close()

    def _mouse_button(self, _win, button: int, action: int, _mods: int) -> None:
        if action == glfw.PRESS:
            self._button, self._cursor = button, glfw.get_cursor_pos(self._win)
        elif button == self._button:
            self._button = None

    def _cursor_pos(self, _win, x: float, y: float) -> None:
        if self._button is not None and self._cursor is not None:
            self.drag(x - self._cursor[0], y - self._cursor[1], self._button)
        self._cursor = (x, y)

    def _dropped(self, _win: Any, paths: Any) -> None:
        if self.on_drop is not None:
            self.on_drop(list(paths))

    def _scroll(self, _win, _x: float, y: float) -> None:
        self.scroll(y)

    def _framebuffer_size(self, _win, w: int, h: int) -> None:
        if w == 0 or h == 0:  # minimised
            return
        self.renderer.resize((w, h))
        if self.camera is not None:
            self.camera.aspect = w / h
        if self.on_resize is not None:
            self.on_resize(w, h)
