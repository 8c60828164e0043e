"""The on-screen text line: real glyphs from pillow's default font, where they were asked for."""

from __future__ import annotations

import numpy as np
import pytest
from boxbodies import box_humanoid, rest_palettes
from PIL import Image, ImageDraw, ImageFont

from snhc.engine.render.camera import Camera
from snhc.engine.render.renderer import Renderer
from snhc.engine.render.text import PAD, GlyphAtlas

SIZE = (320, 240)
LINE = "nancy.wrl frame 12 0.40 s 1.0x 60 fps"


@pytest.fixture
def frames(ctx):
    """The same scene without text, and with LINE drawn at (10, 20)."""
    body = box_humanoid()
    renderer = Renderer(ctx, SIZE)
    handle = renderer.add_body(body)
    cam = Camera.preset("front", body.bounds(), SIZE[0] / SIZE[1])
    renderer.render([(handle, rest_palettes(body))], cam)
    plain = renderer.read_rgb()
    renderer.draw_text(LINE, (10, 20))
    texted = renderer.read_rgb()
    yield plain, texted, renderer._text.atlas
    renderer.release()


def test_text_changes_only_its_box(frames):
    plain, texted, atlas = frames
    changed = np.any(plain != texted, axis=2)
    rows, cols = np.nonzero(changed)
    width = atlas.width(LINE)
    assert rows.min() == 20 - PAD and rows.max() == 20 + atlas.line_height + PAD - 1
    assert cols.min() == 10 - PAD and cols.max() == 10 + width + PAD - 1
    # The box darkens the scene behind it; the glyphs are near white.
    assert (texted[changed].astype(int).sum(axis=1) < plain[changed].astype(int).sum(axis=1)
            ).mean() > 0.5
    assert (texted.min(axis=2) > 230).sum() > 10 * len(LINE.replace(" ", ""))


def test_glyphs_match_pillow_drawing_the_same_font(frames):
    """Where the overlay drew white is, glyph by glyph, where pillow draws the same text."""
    _, texted, atlas = frames
    ours = texted[20:20 + atlas.line_height, 10:10 + atlas.width(LINE)].min(axis=2) > 128
    font = ImageFont.load_default(size=13)
    img = Image.new("L", (ours.shape[1], ours.shape[0]), 0)
    ImageDraw.Draw(img).text((0, 0), LINE, font=font, fill=255)
    ref = np.asarray(img) > 128
    # pillow kerns and positions subpixels; we advance by rounded widths: compare loosely.
    iou = (ours & ref).sum() / (ours | ref).sum()
    assert iou > 0.6


def test_atlas_covers_printable_ascii_and_replaces_the_rest():
    atlas = GlyphAtlas(13)
    assert atlas.width("é") == atlas.width("?")
    assert atlas.width("iiii") < atlas.width("MMMM")  # proportional, like the font
    assert atlas.image.max() == 255 and atlas.line_height >= 13


def test_a_line_wider_than_the_window_wraps_at_its_fields(ctx):
    """The live status at its end in a 640x480 window (659 pixels of text): two lines, each
    in its own box, within the window; the fields stay whole where they fit."""
    status = ("tracker: liveportrait_d3.mp4  33.5s  window 33 fps  end of video after 354 "
              "frames - the avatar holds its last pose")
    size = (640, 480)
    renderer = Renderer(ctx, size)
    renderer.render([], Camera.preset("front", box_humanoid().bounds(), size[0] / size[1]))
    plain = renderer.read_rgb()
    renderer.draw_text(status, (8, 8))
    texted = renderer.read_rgb()
    atlas = renderer._text.atlas
    lines = renderer._text.lines(status, (8, 8), size)
    assert [line for line, _ in lines] == [
        "tracker: liveportrait_d3.mp4  33.5s  window 33 fps",
        "end of video after 354 frames - the avatar holds its last pose"]
    assert " ".join(line for line, _ in lines).split() == status.split()  # nothing lost
    rows, cols = np.nonzero(np.any(plain != texted, axis=2))
    step = atlas.line_height + 2 * PAD
    assert rows.min() == 8 - PAD and rows.max() == 8 + step + atlas.line_height + PAD - 1
    widest = max(atlas.width(line) for line, _ in lines)
    assert cols.max() == 8 + widest + PAD - 1 < size[0]
    renderer.release()


def test_wrapping_keeps_a_line_that_fits_and_breaks_a_long_field_between_words():
    atlas = GlyphAtlas(13)
    assert atlas.wrap(LINE, 10_000) == [LINE]
    assert atlas.wrap("", 100) == [""]
    field = "one two three four five six seven eight"
    lines = atlas.wrap(f"short  {field}", atlas.width("one two three"))
    assert lines == ["short", "one two three", "four five six", "seven eight"]
    assert atlas.wrap("unbreakable", 5) == ["unbreakable"]  # a word wider stays whole
