"""The engine loop and its backends: one loop (`base.run`) drives a scene through a backend.

- `window/`: a glfw window, swapped onto the screen, at the player's clock (`DisplayTimer`):
  `snhc play`, `demo`, `track --play`.
- `headless/`: an offscreen EGL framebuffer read back into a video, a GIF or PNG frames, frame
  k at exactly k / fps (`FrameTimer`): `snhc render`, `demo`, `snhc.render()`.
- `nosurface/`: no GL at all, the systems do the work (VMC out), at the source's own rate in
  real time (`RealTime`): `snhc stream`.

Every backend with a renderer is framed by one rule (`Engine.frame_camera`). See
docs/engine.md, "The engine loop and its backends".
"""

from snhc.engine.loop.base import Backend, Frame, Timer, run
from snhc.engine.loop.timers import DisplayTimer, FrameTimer, LiveTimer, Pacer, RealTime

__all__ = ["Backend", "DisplayTimer", "Frame", "FrameTimer", "LiveTimer", "Pacer", "RealTime",
           "Timer", "run"]
