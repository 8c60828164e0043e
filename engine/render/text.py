"""On-screen text: a glyph atlas made with pillow's default font at start-up.

Glyphs sit in fixed cells of an R8 texture; each character is a quad placed at the pen
position and advanced by the glyph's own width, so the text keeps the font's proportions.
A translucent dark box behind each line keeps it readable over any background. A line wider
than the viewport wraps at its fields (two spaces apart), or else at a space, onto the lines
below, so a long status ("... end of video after 354 frames - the avatar holds its last
pose") is read whole in a small window.
"""

from __future__ import annotations

import moderngl
import numpy as np
from PIL import Image, ImageDraw, ImageFont

from snhc.engine.render.shaders import program, uniform

FIRST, LAST = 32, 126  # printable ASCII; anything else is drawn as "?"
SOLID = LAST + 1  # an all-white cell, for the background box
COLUMNS = 16
PAD = 3  # pixels of box around the text
INSET = 2  # glyphs sit this far into their cells: antialiased ink may start left of the pen


class GlyphAtlas:
    """Glyph images of one font in a grid, with per-glyph advances (pixels)."""

    def __init__(self, size: int = 13) -> None:
        font = ImageFont.load_default(size=size)
        if not isinstance(font, ImageFont.FreeTypeFont):  # a bitmap font has no sizes
            raise RuntimeError("the status line needs Pillow built with FreeType")
        ascent, descent = font.getmetrics()
        codes = list(range(FIRST, SOLID + 1))
        self.advance = {c: int(round(font.getlength(chr(c)))) for c in codes[:-1]}
        self.advance[SOLID] = 1
        self.cell = (max(self.advance.values()) + 2 * INSET, ascent + descent)
        rows = -(-len(codes) // COLUMNS)
        img = Image.new("L", (self.cell[0] * COLUMNS, self.cell[1] * rows), 0)
        draw = ImageDraw.Draw(img)
        for i, c in enumerate(codes):
            x, y = self._origin(i)
            if c == SOLID:
                draw.rectangle([x, y, x + self.cell[0] - 1, y + self.cell[1] - 1], fill=255)
            else:
                draw.text((x + INSET, y), chr(c), font=font, fill=255)
        self.image = np.asarray(img)
        self.line_height = self.cell[1]

    def _origin(self, index: int) -> tuple[int, int]:
        return (index % COLUMNS) * self.cell[0], (index // COLUMNS) * self.cell[1]

    def uv_box(self, code: int) -> tuple[float, float, float, float]:
        """(u0, v0, u1, v1) of a glyph cell, v downward from the image's top row."""
        h, w = self.image.shape
        x, y = self._origin(code - FIRST)
        return x / w, y / h, (x + self.cell[0]) / w, (y + self.cell[1]) / h

    def width(self, text: str) -> int:
        return sum(self.advance[_code(ch)] for ch in text)

    def wrap(self, text: str, width: int) -> list[str]:
        """`text` as lines of at most `width` pixels where it can be: a field (the status
        line's parts, two spaces apart) goes whole onto the line if it fits, else it starts
        a line of its own, broken between words if it is wider; one word stays whole."""
        lines: list[str] = []
        for field in text.split("  "):
            if lines and self.width(f"{lines[-1]}  {field}") <= width:
                lines[-1] += "  " + field
                continue
            first, *words = field.split(" ")
            lines.append(first)
            for word in words:
                if self.width(f"{lines[-1]} {word}") <= width:
                    lines[-1] += " " + word
                else:
                    lines.append(word)
        return lines


def _code(ch: str) -> int:
    c = ord(ch)
    return c if FIRST <= c <= LAST else ord("?")


class TextOverlay:
    """Draws text lines into the bound framebuffer, in pixel coordinates from the top-left."""

    def __init__(self, ctx: moderngl.Context, font_size: int = 13) -> None:
        self.ctx = ctx
        self.atlas = GlyphAtlas(font_size)
        h, w = self.atlas.image.shape
        # The atlas rows go top-down; GL textures bottom-up: upload flipped, flip v back below.
        self.texture = ctx.texture((w, h), 1, np.ascontiguousarray(self.atlas.image[::-1]))
        self.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.prog = program(ctx, "text.vert.glsl", "text.frag.glsl")
        self.vbo = ctx.buffer(reserve=64 * 1024, dynamic=True)
        self.vao = ctx.vertex_array(
            self.prog, [(self.vbo, "2f 2f 4f", "in_pixel", "in_uv", "in_color")])

    def quads(self, text: str, pos: tuple[int, int], scale: int = 1) -> np.ndarray:
        """(6 * (len + 1), 8) vertices of one line: the background box, then one quad per
        character."""
        cw, ch = self.atlas.cell
        x0, y0 = pos
        width = self.atlas.width(text) * scale
        verts = [_quad(x0 - PAD, y0 - PAD, width + 2 * PAD, ch * scale + 2 * PAD,
                       self.atlas.uv_box(SOLID), (0.0, 0.0, 0.0, 0.5))]
        x = x0
        for c in map(_code, text):
            verts.append(_quad(x - INSET * scale, y0, cw * scale, ch * scale, self.atlas.uv_box(c),
                               (1.0, 1.0, 1.0, 1.0)))
            x += self.atlas.advance[c] * scale
        return np.concatenate(verts).astype(np.float32)

    def lines(self, text: str, pos: tuple[int, int], viewport: tuple[int, int],
              scale: int = 1) -> list[tuple[str, tuple[int, int]]]:
        """The lines `text` is drawn as in `viewport`, each with its top-left corner."""
        room = max(1, (viewport[0] - pos[0] - PAD) // scale)
        step = self.atlas.line_height * scale + 2 * PAD
        return [(line, (pos[0], pos[1] + k * step))
                for k, line in enumerate(self.atlas.wrap(text, room))]

    def draw(self, text: str, pos: tuple[int, int], viewport: tuple[int, int],
             scale: int = 1) -> None:
        data = np.concatenate([self.quads(line, at, scale)
                               for line, at in self.lines(text, pos, viewport, scale)])
        if data.nbytes > self.vbo.size:
            self.vbo.orphan(data.nbytes)
        self.vbo.write(data.tobytes())
        uniform(self.prog, "u_viewport").value = tuple(float(v) for v in viewport)
        uniform(self.prog, "u_atlas").value = 3
        self.texture.use(3)
        ctx = self.ctx
        ctx.viewport = (0, 0, *viewport)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        self.vao.render(vertices=len(data))
        ctx.disable(moderngl.BLEND)

    def release(self) -> None:
        for obj in (self.vao, self.vbo, self.texture, self.prog):
            obj.release()


def _quad(x, y, w, h, uv, color) -> np.ndarray:
    u0, v0, u1, v1 = uv
    corners = [(x, y, u0, v0), (x + w, y, u1, v0), (x + w, y + h, u1, v1),
               (x, y, u0, v0), (x + w, y + h, u1, v1), (x, y + h, u0, v1)]
    return np.array([(*c, *color) for c in corners], np.float64)
