"""The renderer: moderngl, GLSL 330 linear-blend skinning, instancing, cameras, contexts.

    ctx = headless_context()                       # EGL (OSMesa only as a fallback)
    renderer = Renderer(ctx, (640, 480))
    mesh = renderer.add_body(body)
    camera = Camera.preset("front", body.bounds(), 640 / 480)
    renderer.render([(mesh, palettes)], camera)    # palettes (N, J, 4, 4): N characters
    image = renderer.read_rgb()                    # (480, 640, 3) uint8, top row first

The glfw window is the engine loop's window backend, `engine.loop.window` (imported on
demand: it needs a display).
See docs/rendering.md.
"""

from snhc.engine.render.camera import Camera
from snhc.engine.render.context import headless_context, release_context
from snhc.engine.render.renderer import Floor, MeshHandle, Renderer

__all__ = ["Camera", "Floor", "MeshHandle", "Renderer", "headless_context", "release_context"]
