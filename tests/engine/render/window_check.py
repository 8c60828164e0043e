"""Run under Xvfb by test_window.py: opens a glfw window and reports what it saw as JSON.

    xvfb-run -a -s "-screen 0 800x600x24" python window_check.py OUT_DIR [--egl-first]

With --egl-first it renders with a headless EGL context and releases it before opening the
window, the sequence that kills a process without eglReleaseThread (docs/platform.md).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import glfw
import numpy as np
from boxbodies import box_humanoid, rest_palettes, rotation_about

from snhc.engine.render.camera import Camera
from snhc.engine.render.context import headless_context, release_context
from snhc.engine.render.renderer import Renderer
from snhc.engine.render.window import Window

SIZE = (320, 240)


def egl_first(body) -> None:
    ctx = headless_context()
    renderer = Renderer(ctx, SIZE)
    renderer.render([(renderer.add_body(body), rest_palettes(body))],
                    Camera.preset("front", body.bounds(), SIZE[0] / SIZE[1]))
    renderer.read_rgb()
    renderer.release()
    release_context(ctx)


def main(out: Path, first_egl: bool) -> dict:
    body = box_humanoid()
    if first_egl:
        egl_first(body)
    win = Window(SIZE, "snhc window test", vsync=False)
    report = {"framebuffer_size": win.framebuffer_size, "gl": win.ctx.info["GL_RENDERER"]}
    mesh = win.renderer.add_body(body)
    cam = win.frame(body.bounds(), "front")
    palettes = rest_palettes(body)
    lift = rotation_about(body.joints[body.joint_index("l_shoulder")].center, "z", 90)
    palettes[0, body.joint_index("l_shoulder")] = lift
    palettes[0, body.joint_index("l_elbow")] = lift
    for _ in range(3):  # a few real frames through the swap chain
        win.poll()
        win.draw([(mesh, palettes)])
        win.swap()
    win.draw([(mesh, palettes)])
    np.save(out / "front.npy", win.screenshot())
    win.draw([(mesh, palettes)], text="window_check frame 3")
    np.save(out / "text.npy", win.screenshot())
    report["camera"] = {"distance": cam.distance, "aspect": cam.aspect}

    start = (cam.yaw, cam.pitch)
    win.drag(100, 0)  # left-drag right: the camera goes round to the humanoid's right
    win.drag(0, 50)
    report["orbit"] = [cam.yaw - start[0], cam.pitch - start[1]]
    target = np.array(cam.target, copy=True)
    win.drag(30, 0, glfw.MOUSE_BUTTON_RIGHT)
    report["pan"] = list(np.asarray(cam.target) - target)
    d = cam.distance
    win.scroll(2)
    report["zoom"] = cam.distance / d

    glfw.set_window_size(win._win, 200, 150)
    for _ in range(20):
        win.poll()
        if win.framebuffer_size == (200, 150):
            break
        glfw.wait_events_timeout(0.05)
    win.poll()
    win.draw([(mesh, palettes)])
    report["resized"] = {"framebuffer": win.framebuffer_size,
                         "renderer": list(win.renderer.size),
                         "screenshot": list(win.screenshot().shape),
                         "aspect": cam.aspect}
    report["gl_error"] = win.ctx.error
    win.close()
    return report


if __name__ == "__main__":
    out_dir = Path(sys.argv[1])
    result = main(out_dir, "--egl-first" in sys.argv)
    (out_dir / "report.json").write_text(json.dumps(result))
    print(json.dumps(result))
