"""The renderer: skinned, instanced, lit bodies on a checkered floor with planar shadows.

One `render` call draws each mesh once, with one instance per palette (per character), after
uploading every palette of the frame into one float texture. See docs/rendering.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import moderngl
import numpy as np

from snhc.content.model import Body
from snhc.engine.render.camera import Camera
from snhc.engine.render.mesh import MATERIAL_TEXELS, VERTEX_ATTRIBUTES, VERTEX_FORMAT, mesh_data
from snhc.engine.render.shaders import program, uniform
from snhc.engine.render.size import check_size

if TYPE_CHECKING:
    from snhc.engine.render.text import TextOverlay

BACKGROUND = (0.78, 0.82, 0.88)
# The key light comes from the humanoid's right, in front and above, so that in the front and
# three-quarter views the shadow falls beside the figure, behind its left side, not under it.
LIGHT_DIR = np.array([0.4, -0.75, -0.55])  # the direction the key light travels
FILL_DIR = np.array([-0.6, -0.2, -0.5])  # a weak fill from the other side
KEY_COLOR = (0.78, 0.75, 0.7)
FILL_COLOR = (0.22, 0.25, 0.3)
# (direction travelled, RGB colour), key first: the lights until `set_lights` says otherwise
DEFAULT_LIGHTS = ((tuple(LIGHT_DIR), KEY_COLOR), (tuple(FILL_DIR), FILL_COLOR))
MAX_LIGHTS = 4  # the size of the shader's light arrays
SHADOW_STRENGTH = 0.45
FLOOR_EXTENT = 12.0  # floor half-size, in body heights
FLOOR_TILE = 0.25  # checker square, in body heights


@dataclass
class MeshHandle:
    """A body's GPU buffers; made by `Renderer.add_body`."""

    name: str
    num_joints: int
    num_vertices: int
    num_triangles: int
    bounds: np.ndarray  # (2, 3) rest-pose bounds
    opaque_indices: int  # the index range [0, opaque) is opaque; [opaque, 3 T) is see-through
    vao: moderngl.VertexArray = field(repr=False)
    shadow_vao: moderngl.VertexArray = field(repr=False)
    flat_vao: moderngl.VertexArray = field(repr=False)  # unskinned, for comparisons
    materials: moderngl.Texture = field(repr=False)
    buffers: tuple = field(repr=False, default=())

    def release(self) -> None:
        """Free the GPU objects (e.g. when the app loads another model)."""
        for obj in (self.vao, self.shadow_vao, self.flat_vao, self.materials, *self.buffers):
            obj.release()


@dataclass
class Floor:
    y: float = 0.0
    center: tuple[float, float] = (0.0, 0.0)  # x, z
    extent: float = FLOOR_EXTENT * 1.75
    tile: float = FLOOR_TILE * 1.75
    visible: bool = True

    @classmethod
    def under(cls, bounds: np.ndarray) -> Floor:
        """A floor at the bottom of `bounds`, sized to its height."""
        lo, hi = np.asarray(bounds, dtype=np.float64)
        height = float(hi[1] - lo[1]) or 1.0
        return cls(y=float(lo[1]), center=(float(lo[0] + hi[0]) / 2, float(lo[2] + hi[2]) / 2),
                   extent=FLOOR_EXTENT * height, tile=FLOOR_TILE * height)


class Renderer:
    """Draws bodies into an offscreen framebuffer, or into `framebuffer` (a window's screen)."""

    _mask: moderngl.Texture  # the figure mask and its framebuffer, made per size
    _mask_fbo: moderngl.Framebuffer

    def __init__(
        self,
        ctx: moderngl.Context,
        size: tuple[int, int],
        *,
        framebuffer: moderngl.Framebuffer | None = None,
        shadows: bool = True,
        background: tuple[float, float, float] = BACKGROUND,
        samples: int = 0,
    ) -> None:
        """`samples` > 0 renders offscreen with that many MSAA samples (smooth edges, for
        videos and stills; it costs fragment work on llvmpipe). A window asks glfw instead."""
        self.ctx = ctx
        self.samples = samples
        self.shadows = shadows
        self.background = background
        self.floor: Floor | None = None  # set from the first body added, or by the caller
        self.draw_calls = 0  # draw calls made by the last `render`, floor included
        self._screen = framebuffer
        self._lit = program(ctx, "skin.vert.glsl", "lit.frag.glsl", SKINNING=1, SHADOW=0,
                            MAX_LIGHTS=MAX_LIGHTS)
        self._flat = program(ctx, "skin.vert.glsl", "lit.frag.glsl", SKINNING=0, SHADOW=0,
                             MAX_LIGHTS=MAX_LIGHTS)
        self._shadow = program(ctx, "skin.vert.glsl", "shadow.frag.glsl", SKINNING=1, SHADOW=1)
        self._floor_prog = program(ctx, "floor.vert.glsl", "floor.frag.glsl")
        corners = np.array([-1, -1, 1, -1, -1, 1, 1, 1], np.float32)
        self._floor_vbo = ctx.buffer(corners.tobytes())
        self._floor_vao = ctx.vertex_array(
            self._floor_prog, [(self._floor_vbo, "2f", "in_corner")],
            mode=moderngl.TRIANGLE_STRIP)
        self._palette: moderngl.Texture | None = None
        self._text: TextOverlay | None = None
        self.lights: list[tuple[np.ndarray, np.ndarray]] = []
        self.set_lights(DEFAULT_LIGHTS)
        self.size: tuple[int, int] = (0, 0)
        self.resize(check_size(size))  # a window resized later may go below the minimum

    # -- setup -------------------------------------------------------------------------------
    def resize(self, size: tuple[int, int]) -> None:
        """Match a new window or image size (recreates the offscreen targets)."""
        size = (max(int(size[0]), 1), max(int(size[1]), 1))
        if size == self.size:
            return
        self.size = size
        if self._screen is None:
            self._release_offscreen()
            self._color = self.ctx.renderbuffer(size, 4, samples=self.samples)
            self._depth = self.ctx.depth_renderbuffer(size, samples=self.samples)
            self._fbo = self.ctx.framebuffer([self._color], self._depth)
            # A multisampled image is resolved into a plain one before it is read.
            self._resolved = (self.ctx.simple_framebuffer(size) if self.samples else None)
        else:
            self._fbo = self._screen
        if hasattr(self, "_mask_fbo"):
            self._mask_fbo.release()
            self._mask.release()
        self._mask = self.ctx.texture(size, 1, dtype="f1")
        self._mask.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self._mask_fbo = self.ctx.framebuffer([self._mask])

    def add_body(self, body: Body) -> MeshHandle:
        """Upload `body` as one vertex buffer; the first body added also places the floor."""
        data = mesh_data(body)
        if len(data.vertices) == 0:
            raise ValueError(f"body {body.name!r} has no triangles to draw")
        vbo = self.ctx.buffer(data.vertices.tobytes())
        ibo = self.ctx.buffer(data.indices.tobytes())
        content = [(vbo, VERTEX_FORMAT, *VERTEX_ATTRIBUTES)]
        shadow_content = [(vbo, "3f 12x 4u2 4f 4x", "in_position", "in_joints", "in_weights")]
        flat_content = [(vbo, "3f 3f 24x 1u4", "in_position", "in_normal", "in_material")]
        materials = self.ctx.texture((MATERIAL_TEXELS, len(data.materials)), 4,
                                     data.materials.tobytes(), dtype="f4")
        materials.filter = (moderngl.NEAREST, moderngl.NEAREST)
        handle = MeshHandle(
            name=body.name, num_joints=data.num_joints, num_vertices=len(data.vertices),
            num_triangles=len(data.indices) // 3, bounds=data.bounds,
            opaque_indices=data.opaque_indices,
            vao=self.ctx.vertex_array(self._lit, content, ibo, 4),
            shadow_vao=self.ctx.vertex_array(self._shadow, shadow_content, ibo, 4),
            flat_vao=self.ctx.vertex_array(self._flat, flat_content, ibo, 4),
            materials=materials, buffers=(vbo, ibo),
        )
        if self.floor is None:
            self.floor = Floor.under(data.bounds)
        return handle

    def set_lights(self, lights) -> None:
        """Light the scene with directional `lights`: (direction travelled, RGB colour) pairs.

        The first is the key light: it also gives the specular highlight and, when it travels
        downward, casts the floor shadow. No lights leave only the hemisphere ambient.
        """
        lights = list(lights)
        if len(lights) > MAX_LIGHTS:
            raise ValueError(f"{len(lights)} lights: the renderer takes at most {MAX_LIGHTS}")
        checked = []
        for direction, color in lights:
            d = np.asarray(direction, dtype=np.float64).reshape(-1)
            c = np.asarray(color, dtype=np.float64).reshape(-1)
            length = float(np.linalg.norm(d)) if d.shape == (3,) else 0.0
            if not (math.isfinite(length) and length > 0):
                raise ValueError(f"a light direction must be a non-zero 3-vector, got {direction}")
            if c.shape != (3,) or not np.isfinite(c).all():
                raise ValueError(f"a light colour must be an RGB triple, got {color}")
            checked.append((d / length, c))
        self.lights = checked

    # -- drawing -----------------------------------------------------------------------------
    def render(
        self,
        items: list[tuple[MeshHandle, np.ndarray]],
        camera: Camera,
        *,
        skinning: bool = True,
    ) -> None:
        """Draw every (mesh, palettes (N, J, 4, 4)) item: N instances of the mesh, one draw each.

        `skinning=False` draws the meshes in the rest pose without reading the palettes (one
        instance each); it exists to measure what skinning costs.
        """
        batches = self._upload_palettes(items)
        self.draw_calls = 0
        vp = _mat(camera.view_projection())
        self._set_uniforms(vp, camera)
        ctx = self.ctx
        if self._casts_shadow() and skinning:
            self._mask_fbo.use()
            self._mask_fbo.clear(0.0, 0.0, 0.0, 0.0)
            ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
            for handle, first, count in batches:
                self._shadow["u_first_instance"] = first
                handle.shadow_vao.render(instances=count)
                self.draw_calls += 1
        else:
            self._mask_fbo.clear(0.0, 0.0, 0.0, 0.0)
        self._fbo.use()
        ctx.viewport = (0, 0, *self.size)
        self._fbo.clear(*self.background, 1.0, depth=1.0)
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)
        self._draw_bodies(batches, skinning, see_through=False)
        self._draw_floor(vp)
        if any(h.opaque_indices < 3 * h.num_triangles for h, _, _ in batches):
            # See-through segments last, blended over everything, without writing depth.
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            self._fbo.depth_mask = False
            self._draw_bodies(batches, skinning, see_through=True)
            self._fbo.depth_mask = True
            ctx.disable(moderngl.BLEND)

    def _draw_bodies(self, batches, skinning: bool, see_through: bool) -> None:
        for handle, first, count in batches:
            start, end = handle.opaque_indices, 3 * handle.num_triangles
            if not see_through:
                start, end = 0, start
            if end == start:
                continue
            handle.materials.use(1)
            if skinning:
                self._lit["u_first_instance"] = first
                handle.vao.render(vertices=end - start, first=start, instances=count)
            else:
                handle.flat_vao.render(vertices=end - start, first=start)
            self.draw_calls += 1

    def draw_text(self, text: str, pos: tuple[int, int] = (8, 8), scale: int = 1) -> None:
        """Draw one line of text over the last frame; `pos` = top-left corner in pixels."""
        if self._text is None:
            from snhc.engine.render.text import TextOverlay

            self._text = TextOverlay(self.ctx)
        self._fbo.use()
        self._text.draw(text, pos, self.size, scale)

    def read_rgb(self) -> np.ndarray:
        """The current image as (H, W, 3) uint8, top row first."""
        w, h = self.size
        source = self._fbo
        if self._screen is None and self._resolved is not None:
            self.ctx.copy_framebuffer(self._resolved, self._fbo)
            source = self._resolved
        raw = source.read(viewport=(0, 0, w, h), components=3, alignment=1)
        return np.frombuffer(raw, np.uint8).reshape(h, w, 3)[::-1].copy()

    def release(self) -> None:
        self._release_offscreen()
        for obj in (self._mask_fbo, self._mask, self._palette, self._floor_vao, self._floor_vbo):
            if obj is not None:
                obj.release()

    # -- internals ---------------------------------------------------------------------------
    def _upload_palettes(self, items) -> list[tuple[MeshHandle, int, int]]:
        """Write all palettes into one RGBA32F texture: a row per instance, 4 texels per joint."""
        arrays, batches, row = [], [], 0
        for handle, palettes in items:
            p = np.asarray(palettes, dtype=np.float32)
            if p.ndim == 3:
                p = p[None]
            if p.shape[1:] != (handle.num_joints, 4, 4):
                raise ValueError(f"palettes for {handle.name!r} must be (N, {handle.num_joints},"
                                 f" 4, 4), got {p.shape}")
            arrays.append(p)
            batches.append((handle, row, len(p)))
            row += len(p)
        if not arrays:
            return []
        width = 4 * max(p.shape[1] for p in arrays)
        limit = self.ctx.info["GL_MAX_TEXTURE_SIZE"]
        if width > limit or row > limit:
            raise ValueError(f"{row} characters of up to {width // 4} joints exceed the palette "
                             f"texture limit ({limit} rows, {limit // 4} joints): render fewer "
                             "characters per frame")
        if self._palette is None or self._palette.width < width or self._palette.height < row:
            old = (0, 0)
            if self._palette is not None:
                old = self._palette.size
                self._palette.release()
            self._palette = self.ctx.texture((max(width, old[0]), max(row, old[1], 1)), 4,
                                             dtype="f4")
            self._palette.filter = (moderngl.NEAREST, moderngl.NEAREST)
        row = 0
        for p in arrays:
            # Texel c of joint j = column c of its matrix: transpose each (4, 4) row-major block.
            texels = np.ascontiguousarray(p.transpose(0, 1, 3, 2))
            self._palette.write(texels.tobytes(), viewport=(0, row, 4 * p.shape[1], len(p)))
            row += len(p)
        self._palette.use(0)
        return batches

    def _casts_shadow(self) -> bool:
        """Shadows on, a visible floor, and a key light that travels downward onto it."""
        floor = self.floor
        return bool(self.shadows and floor is not None and floor.visible and self.lights
                    and self.lights[0][0][1] < -1e-3)

    def _set_uniforms(self, vp: bytes, camera: Camera) -> None:
        floor_y = self.floor.y if self.floor else 0.0
        dirs = np.zeros((MAX_LIGHTS, 3), np.float32)
        colors = np.zeros((MAX_LIGHTS, 3), np.float32)
        for i, (d, c) in enumerate(self.lights):
            dirs[i], colors[i] = d, c
        key = tuple(dirs[0]) if self.lights else (0.0, -1.0, 0.0)
        for prog in (self._lit, self._flat, self._shadow):
            _set(prog, "u_view_projection", vp)
            _set(prog, "u_palette", 0)
            _set(prog, "u_materials", 1)
            _set(prog, "u_num_lights", len(self.lights))
            _set(prog, "u_light_dirs", dirs.tobytes())
            _set(prog, "u_light_colors", colors.tobytes())
            _set(prog, "u_light_dir", key)  # the shadow pass slides vertices along the key
            _set(prog, "u_eye", tuple(camera.eye))
            _set(prog, "u_floor_y", floor_y)

    def _draw_floor(self, vp: bytes) -> None:
        f = self.floor
        if f is None or not f.visible:
            return
        prog = self._floor_prog
        _set(prog, "u_view_projection", vp)
        for name, value in (("u_floor_y", f.y), ("u_floor_center", f.center),
                            ("u_floor_extent", f.extent), ("u_tile", f.tile),
                            ("u_background", self.background), ("u_viewport", self.size),
                            ("u_shadow_strength", SHADOW_STRENGTH), ("u_shadow_mask", 2)):
            _set(prog, name, value)
        self._mask.use(2)
        self._floor_vao.render()
        self.draw_calls += 1

    def _release_offscreen(self) -> None:
        if self._screen is None and hasattr(self, "_fbo"):
            # moderngl rebinds its current framebuffer after creating objects: it must not be
            # one we delete, or the next framebuffer created anywhere raises INVALID_OPERATION.
            self.ctx.detect_framebuffer(0).use()
            for obj in (self._fbo, self._color, self._depth, self._resolved):
                if obj is not None:
                    obj.release()


def _mat(m: np.ndarray) -> bytes:
    """A numpy (4, 4) matrix as GLSL's column-major mat4 bytes."""
    return np.ascontiguousarray(m.T, dtype=np.float32).tobytes()


def _set(prog: moderngl.Program, name: str, value) -> None:
    """Set a uniform if the compiler kept it (unused uniforms are optimised away)."""
    if name not in prog:
        return
    if isinstance(value, bytes):
        uniform(prog, name).write(value)
    else:
        uniform(prog, name).value = value
