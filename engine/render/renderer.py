"""The renderer: skinned, instanced, lit bodies on a checkered floor with planar shadows.

One `render` call draws each mesh once per base-colour texture it has (once for an untextured
body), with one instance per palette (per character), after uploading every palette of the
frame into one float texture. Textures are sRGB (decoded to linear light when sampled, with
mipmaps); glTF materials are lit in linear light and written back as sRGB. See
docs/rendering.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

import moderngl
import numpy as np

from snhc.content.model import Body, Texture
from snhc.engine.render import lod
from snhc.engine.render.camera import Camera
from snhc.engine.render.mesh import (
    MATERIAL_TEXELS,
    VERTEX_ATTRIBUTES,
    VERTEX_FORMAT,
    LodDraws,
    mesh_data,
)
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
GL_SRGB8_ALPHA8 = 0x8C43  # the texture format that makes GL decode sRGB texels to linear
TEXTURE_UNIT = 3  # 0: palettes, 1: materials, 2: the shadow mask
FLOOR_EXTENT = 12.0  # floor half-size, in body heights
FLOOR_TILE = 0.25  # checker square, in body heights


@dataclass
class LodHandle:
    """One level of detail of a mesh: an index buffer over the mesh's vertices, its draws."""

    error: float  # model units (content.lod)
    num_triangles: int
    opaque_indices: int
    ranges: tuple
    vao: moderngl.VertexArray = field(repr=False)
    shadow_vao: moderngl.VertexArray = field(repr=False)
    index_buffer: moderngl.Buffer = field(repr=False)
    closed: bool = False  # back faces never show (mesh.closed_surface): culled with `lod`

    def release(self) -> None:
        for obj in (self.vao, self.shadow_vao, self.index_buffer):
            obj.release()


@dataclass
class FrameStats:
    """What the last `render` drew: characters by level (0 = full), culled ones, triangles."""

    characters: list[int] = field(default_factory=list)  # drawn, per level
    culled: int = 0  # neither the character nor its shadow in view
    triangles: int = 0  # in the lit pass
    shadow_triangles: int = 0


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
    textures: tuple = field(repr=False, default=())  # base-colour images, by slot
    # (first index, end index, texture slot or -1): one draw each (mesh.MeshData.ranges)
    ranges: tuple = ()
    lods: tuple[LodHandle, ...] = ()  # coarser levels, finest first (with Renderer.lod)
    closed: bool = False  # as LodHandle.closed, for the full mesh (known with Renderer.lod)
    # culling bounds (engine.render.lod): each joint's rest box (J, 2, 3), and used (J,)
    joint_boxes: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 2, 3)))
    joint_used: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0, bool))

    def level(self, k: int) -> MeshHandle | LodHandle:
        """Level k's draws (`vao`, `shadow_vao`, `ranges`, `opaque_indices`); 0: the mesh."""
        return self if k == 0 else self.lods[k - 1]

    def release(self) -> None:
        """Free the GPU objects (e.g. when the app loads another model)."""
        for obj in (self.vao, self.shadow_vao, self.flat_vao, self.materials, *self.buffers,
                    *self.textures, *self.lods):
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
        lod: bool = False,
        culling: bool = True,
    ) -> None:
        """`samples` > 0 renders offscreen with that many MSAA samples (smooth edges, for
        videos and stills; it costs fragment work on llvmpipe). A window asks glfw instead.

        `lod`: draw each character at the level of detail its size on screen needs and the
        shadow pass at the lowest (crowds; bodies added while it is on get their levels).
        `culling`: skip characters that neither they nor their shadow are in view (no pixel
        changes). docs/rendering.md, "Levels of detail and culling"."""
        self.ctx = ctx
        self.samples = samples
        self.shadows = shadows
        self.lod = lod
        self.culling = culling
        self.stats = FrameStats()
        self.background = background
        self.floor: Floor | None = None  # set from the first body added, or by the caller
        self.draw_calls = 0  # draw calls made by the last `render`, floor included
        self._screen = framebuffer
        lit = ("skin.vert.glsl", "lit.frag.glsl", ("light.glsl",))
        self._lit = program(ctx, *lit, SKINNING=1, SHADOW=0, PER_VERTEX=0, MAX_LIGHTS=MAX_LIGHTS)
        # the coarser levels of detail, lit per vertex (far characters: fewer fragments' work)
        self._lit_far = program(ctx, *lit, SKINNING=1, SHADOW=0, PER_VERTEX=1,
                                MAX_LIGHTS=MAX_LIGHTS)
        self._flat = program(ctx, *lit, SKINNING=0, SHADOW=0, PER_VERTEX=0,
                             MAX_LIGHTS=MAX_LIGHTS)
        self._shadow = program(ctx, "skin.vert.glsl", "shadow.frag.glsl", SKINNING=1, SHADOW=1,
                               PER_VERTEX=0)
        self._floor_prog = program(ctx, "floor.vert.glsl", "floor.frag.glsl")
        corners = np.array([-1, -1, 1, -1, -1, 1, 1, 1], np.float32)
        self._floor_vbo = ctx.buffer(corners.tobytes())
        self._floor_vao = ctx.vertex_array(
            self._floor_prog, [(self._floor_vbo, "2f", "in_corner")],
            mode=moderngl.TRIANGLE_STRIP)
        self._palette: moderngl.Texture | None = None
        self._white = ctx.texture((1, 1), 4, b"\xff" * 4)  # what an untextured draw samples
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
        """Upload `body` as one vertex buffer; the first body added also places the floor.
        With `lod` on, its levels of detail come too (`lod.lods_of`: a pack's, or made now)."""
        data = mesh_data(body, lod.lods_of(body) if self.lod else None)
        if len(data.vertices) == 0:
            raise ValueError(f"body {body.name!r} has no triangles to draw")
        vbo = self.ctx.buffer(data.vertices.tobytes())
        ibo = self.ctx.buffer(data.indices.tobytes())
        content = [(vbo, VERTEX_FORMAT, *VERTEX_ATTRIBUTES)]
        shadow_content = [(vbo, "3f 12x 4u2 4f 12x", "in_position", "in_joints", "in_weights")]
        flat_content = [(vbo, "3f 3f 24x 1u4 2f", "in_position", "in_normal", "in_material",
                         "in_uv")]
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
            textures=tuple(self._texture(t) for t in data.textures), ranges=tuple(data.ranges),
            lods=tuple(self._lod(level, content, shadow_content) for level in data.lods
                       if len(level.indices)),
            joint_boxes=data.joint_boxes, joint_used=data.joint_used,
            closed=data.closed,
        )
        if self.floor is None:
            self.floor = Floor.under(data.bounds)
        return handle

    def _lod(self, level: LodDraws, content: list, shadow_content: list) -> LodHandle:
        ibo = self.ctx.buffer(level.indices.tobytes())
        return LodHandle(
            error=level.error, num_triangles=len(level.indices) // 3,
            opaque_indices=level.opaque_indices, ranges=tuple(level.ranges),
            vao=self.ctx.vertex_array(self._lit_far, content, ibo, 4),
            shadow_vao=self.ctx.vertex_array(self._shadow, shadow_content, ibo, 4),
            index_buffer=ibo, closed=level.closed)

    def _texture(self, image: Texture) -> moderngl.Texture:
        """An sRGB texture with mipmaps from a body's image bytes (capped at the GL limit)."""
        import io

        from PIL import Image

        limit = self.ctx.info["GL_MAX_TEXTURE_SIZE"]
        with Image.open(io.BytesIO(image.data)) as source:
            rgba = source.convert("RGBA")
        if max(rgba.size) > limit:
            rgba.thumbnail((limit, limit))
        texture = self.ctx.texture(rgba.size, 4, rgba.tobytes(), internal_format=GL_SRGB8_ALPHA8)
        texture.build_mipmaps()
        # bilinear within the nearest mip level: trilinear cost 18-21 % of the frame on
        # llvmpipe (Michelle, 640x480), this 5-7 % (benchmarks/bench_render.py)
        texture.filter = (moderngl.LINEAR_MIPMAP_NEAREST, moderngl.LINEAR)
        texture.repeat_x = texture.repeat_y = image.repeat
        return texture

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
        """Draw every (mesh, palettes (N, J, 4, 4)) item: N instances of the mesh, one instanced
        draw per level of detail in use (one without `lod`) and per texture range.

        `skinning=False` draws the meshes in the rest pose without reading the palettes (one
        instance each); it exists to measure what skinning costs.
        """
        vp = camera.view_projection()
        shadow = self._casts_shadow() and skinning
        draws, shadows = self._upload_palettes(items, camera, vp, shadow, skinning)
        self.draw_calls = 0
        self._set_uniforms(_mat(vp), camera)
        ctx = self.ctx
        self._mask_fbo.clear(0.0, 0.0, 0.0, 0.0)
        if shadow:
            self._mask_fbo.use()
            ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
            for handle, level, first, count, _ in shadows:
                self._shadow["u_first_instance"] = first
                handle.level(level).shadow_vao.render(instances=count)
                self.draw_calls += 1
        self._fbo.use()
        ctx.viewport = (0, 0, *self.size)
        self._fbo.clear(*self.background, 1.0, depth=1.0)
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)
        self._draw_bodies(draws, skinning, see_through=False)
        self._draw_floor(_mat(vp))
        if any(d.opaque_indices < 3 * d.num_triangles
               for d in (h.level(k) for h, k, _, _, _ in draws)):
            # See-through segments last, blended over everything, without writing depth.
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            self._fbo.depth_mask = False
            self._draw_bodies(draws, skinning, see_through=True)
            self._fbo.depth_mask = True
            ctx.disable(moderngl.BLEND)

    def _draw_bodies(self, draws: list[_Draw], skinning: bool, see_through: bool) -> None:
        for handle, level, first, count, cull in draws:
            handle.materials.use(1)
            if skinning:  # the full mesh is lit per pixel, the coarser levels per vertex
                (self._lit_far if level else self._lit)["u_first_instance"] = first
            d = handle.level(level)
            if cull and not see_through:  # a closed surface: its back faces never show
                self.ctx.enable(moderngl.CULL_FACE)
            for start, end, slot in d.ranges:
                if (start >= d.opaque_indices) != see_through or end == start:
                    continue
                (handle.textures[slot] if slot >= 0 else self._white).use(TEXTURE_UNIT)
                if skinning:
                    d.vao.render(vertices=end - start, first=start, instances=count)
                else:
                    handle.flat_vao.render(vertices=end - start, first=start)
                self.draw_calls += 1
            self.ctx.disable(moderngl.CULL_FACE)

    def draw_text(self, text: str, pos: tuple[int, int] = (8, 8), scale: int = 1) -> None:
        """Draw one line of text over the last frame; `pos` = top-left corner in pixels."""
        if self._text is None:
            from snhc.engine.render.text import TextOverlay

            self._text = TextOverlay(self.ctx)
        self._fbo.use()
        self._text.draw(text, pos, self.size, scale)

    def read_rgb(self) -> np.ndarray:
        """The current image as (H, W, 3) uint8, top row first (waits for the drawing)."""
        w, h = self.size
        raw = self._readable().read(viewport=(0, 0, w, h), components=3, alignment=1)
        return rgb_image(raw, self.size)

    def read_into(self, buffer: moderngl.Buffer) -> None:
        """Start copying the current image into `buffer` (W x H x 3 bytes, bottom row first)
        without waiting for it: a pixel-pack buffer the GL fills while the caller goes on
        (`engine.render.readback.Readback`); `rgb_image(buffer.read(), size)` turns it into
        what `read_rgb` gives."""
        w, h = self.size
        self._readable().read_into(buffer, viewport=(0, 0, w, h), components=3, alignment=1)

    def _readable(self) -> moderngl.Framebuffer:
        """The framebuffer that holds the finished image (a multisampled one resolved first)."""
        if self._screen is None and self._resolved is not None:
            self.ctx.copy_framebuffer(self._resolved, self._fbo)
            return self._resolved
        return self._fbo

    def release(self) -> None:
        self._release_offscreen()
        for obj in (self._mask_fbo, self._mask, self._palette, self._floor_vao, self._floor_vbo,
                    self._white):
            if obj is not None:
                obj.release()

    # -- internals ---------------------------------------------------------------------------
    def _upload_palettes(self, items, camera: Camera, vp: np.ndarray, shadow: bool,
                         skinning: bool) -> tuple[list[_Draw], list[_Draw]]:
        """Write the palettes of the characters to draw into one RGBA32F texture (a row per
        instance, 4 texels per joint) and return the lit pass's draws and the shadow pass's,
        each (mesh, level, first row, count).

        Per item the rows are: the characters in view grouped by level (finest first, each
        group nearest first with `lod`, in the item's order without), then those of which only
        the shadow is in view. The lit pass draws each group; the shadow pass draws each group
        at its shadow level (`_select`) and the shadow-only ones at the lowest, consecutive rows
        of one level in one draw."""
        self.stats = FrameStats()
        arrays: list[np.ndarray] = []
        draws: list[_Draw] = []
        shadows: list[_Draw] = []
        row = 0
        planes = lod.frustum_planes(vp) if self.culling and skinning else None
        for handle, palettes in items:
            p = np.asarray(palettes, dtype=np.float32)
            if p.ndim == 3:
                p = p[None]
            if p.shape[1:] != (handle.num_joints, 4, 4):
                raise ValueError(f"palettes for {handle.name!r} must be (N, {handle.num_joints},"
                                 f" 4, 4), got {p.shape}")
            if not skinning:  # the rest pose, once: nothing to cull or choose
                p = p[:1]
            groups, shadow_levels, casters = (
                self._select(handle, p, camera, planes, shadow) if skinning
                else ([np.arange(1)], [0], np.arange(0)))
            order = np.concatenate([*groups, casters])
            # texel c of joint j = row c of its matrix: numpy's (4, 4) blocks as they are, the
            # characters in draw order
            in_order = len(order) == len(p) and bool((order == np.arange(len(p))).all())
            arrays.append(np.ascontiguousarray(p if in_order else p[order]))
            lowest = len(handle.lods) if self.lod else 0
            shadowed = [*zip(groups, shadow_levels, strict=True), (casters, lowest)]
            for k, rows in enumerate(groups):
                if len(rows):
                    cull = self.lod and handle.level(k).closed and _unmirrored(p[rows])
                    draws.append(_Draw(handle, k, row, len(rows), cull))
                    self._count(handle.level(k).num_triangles, len(rows), k)
                row += len(rows)
            row += len(casters)
            if shadow:
                self._shadow_draws(shadows, handle, row - len(order), shadowed)
            self.stats.culled += len(p) - len(order)
        if row == 0:
            return draws, shadows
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
        for texels in arrays:
            if len(texels):
                self._palette.write(texels, viewport=(0, row, 4 * texels.shape[1], len(texels)))
            row += len(texels)
        self._palette.use(0)
        return draws, shadows

    def _shadow_draws(self, shadows: list[_Draw], handle: MeshHandle, row: int,
                      groups: list[tuple[np.ndarray, int]]) -> None:
        """Append the shadow pass's draws of (rows, level) groups lying from palette row `row`
        on: one draw for consecutive groups of one level."""
        for rows, level in groups:
            if len(rows) == 0:
                continue
            last = shadows[-1] if shadows and shadows[-1].handle is handle else None
            if last and last.level == level and last.first + last.instances == row:
                shadows[-1] = last._replace(instances=last.instances + len(rows))
            else:
                shadows.append(_Draw(handle, level, row, len(rows)))
            self.stats.shadow_triangles += handle.level(level).num_triangles * len(rows)
            row += len(rows)

    def _select(self, handle: MeshHandle, p: np.ndarray, camera: Camera,
                planes: np.ndarray | None, shadow: bool
                ) -> tuple[list[np.ndarray], list[int], np.ndarray]:
        """The instances of `p` to draw, one array of indices per level (0 = full); the level
        each group's shadow is drawn at; and the instances whose shadow alone is in view (their
        shadow is drawn at the lowest level).

        With `lod` a group's shadow takes the coarsest level whose error stays within
        `lod.SHADOW_PIXELS` for its nearest member, and never a finer one than the group's:
        the lowest level for all but the nearest characters."""
        everyone = np.arange(len(p))
        levels = handle.lods if self.lod else ()
        low = len(levels)
        if planes is None and not levels:
            return [everyone], [0], everyone[:0]
        boxes = lod.character_boxes(p, handle.joint_boxes, handle.joint_used)
        seen = np.ones(len(p), dtype=bool) if planes is None else lod.in_view(boxes, planes)
        casters = everyone[:0]
        if shadow and planes is not None and not seen.all():
            floor_y = self.floor.y if self.floor else 0.0
            shade = lod.shadow_boxes(boxes[~seen], self.lights[0][0], floor_y)
            casters = everyone[~seen][lod.in_view(shade, planes)]
        if not levels:
            return [everyone[seen]], [0], casters
        errors = np.array([d.error for d in levels])
        scale = lod.pixels_per_unit(boxes, camera, self.size[1])
        chosen = lod.choose_levels(errors, scale)
        # nearest first within a level (and the finer levels are the nearer): what lies behind
        # fails the depth test before it is shaded
        near_first = np.argsort(-scale, kind="stable")
        groups = [near_first[seen[near_first] & (chosen[near_first] == k)]
                  for k in range(low + 1)]
        shadow_levels = [max(k, int(lod.choose_levels(errors, scale[g[:1]],
                                                      lod.SHADOW_PIXELS)[0]))
                         if len(g) else k for k, g in enumerate(groups)]
        return groups, shadow_levels, casters

    def _count(self, triangles: int, characters: int, level: int) -> None:
        stats = self.stats
        stats.characters += [0] * (level + 1 - len(stats.characters))
        stats.characters[level] += characters
        stats.triangles += triangles * characters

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
        for prog in (self._lit, self._lit_far, self._flat, self._shadow):
            _set(prog, "u_view_projection", vp)
            _set(prog, "u_palette", 0)
            _set(prog, "u_materials", 1)
            _set(prog, "u_texture", TEXTURE_UNIT)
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


class _Draw(NamedTuple):
    """One instanced draw of a frame: `instances` characters from palette row `first`, at level
    `level` of `handle`, with back faces culled if `cull`."""

    handle: MeshHandle
    level: int
    first: int
    instances: int
    cull: bool = False


def _unmirrored(palettes: np.ndarray) -> bool:
    """No palette mirrors the mesh (a negative determinant would turn its front faces back)."""
    return bool((np.linalg.det(palettes[:, 0, :3, :3]) > 0).all())


def rgb_image(raw: bytes, size: tuple[int, int]) -> np.ndarray:
    """GL's bottom-up rows of W x H x 3 bytes as an (H, W, 3) uint8 image, top row first."""
    w, h = size
    return np.frombuffer(raw, np.uint8).reshape(h, w, 3)[::-1].copy()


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
