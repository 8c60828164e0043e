"""The window backend (glfw): `play_window` plays a scene in a window until Esc or close.

`glfw_window.Window` is the window itself (GL 3.3 core context, a `Renderer` on its default
framebuffer, the mouse camera), `keys.py` maps glfw key codes to the player's key names,
`backend.py` holds `WindowBackend` (the engine loop's backend) and `play_window`. Nothing here
imports glfw until a window is asked for.
"""

from snhc.engine.loop.window.backend import NO_DISPLAY, WindowBackend, has_display, play_window

__all__ = ["NO_DISPLAY", "WindowBackend", "has_display", "play_window"]
