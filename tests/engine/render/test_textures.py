"""Base-colour textures on EGL: the image lands where the texture coordinates put it, sRGB
texels are lit in linear light (a texel of sRGB value s draws as an untextured linear colour of
s decoded), MASK cuts, and a real avatar draws its own texture."""

from __future__ import annotations

import io
from dataclasses import replace

import numpy as np
import pytest
from boxbodies import box_humanoid, rest_palettes
from masks import colour_mask

from snhc.content.model import Material, Texture
from snhc.engine.render.camera import Camera
from snhc.engine.render.mesh import mesh_data
from snhc.engine.render.renderer import BACKGROUND, Renderer

SIZE = (160, 200)


def png(pixels: np.ndarray) -> Texture:
    from PIL import Image

    out = io.BytesIO()
    Image.fromarray(pixels.astype(np.uint8)).save(out, "PNG")
    return Texture(out.getvalue(), "image/png", "test")


def textured_torso(texture: Texture, **material) -> tuple:
    """The box humanoid with one textured material on its torso, u across, v up the box."""
    body = box_humanoid()
    torso = next(s for s in body.segments if s.name == "torso")
    lo, hi = torso.positions.min(axis=0), torso.positions.max(axis=0)
    rel = (torso.positions - lo) / (hi - lo)
    torso.uvs = np.stack([rel[:, 0], 1 - rel[:, 1]], axis=1).astype(np.float32)
    body.materials.append(Material("tex", diffuse=(1, 1, 1), texture=texture, linear=True,
                                   **material))
    torso.material = len(body.materials) - 1
    return body, torso


def draw(ctx, body) -> np.ndarray:
    renderer = Renderer(ctx, SIZE, shadows=False)
    try:
        renderer.set_lights([])  # the hemisphere ambient alone: an even light on the front
        cam = Camera.preset("front", body.bounds(), SIZE[0] / SIZE[1])
        renderer.render([(renderer.add_body(body), rest_palettes(body))], cam)
        return renderer.read_rgb()
    finally:
        renderer.release()


def test_the_image_lands_where_the_coordinates_put_it(ctx):
    left_green_right_blue = np.zeros((8, 8, 3))
    left_green_right_blue[:, :4] = (0, 255, 0)
    left_green_right_blue[:, 4:] = (0, 0, 255)
    body, _ = textured_torso(png(left_green_right_blue))
    img = draw(ctx, body)
    green, blue = colour_mask(img, 1), colour_mask(img, 2)
    gx, bx = np.nonzero(green)[1], np.nonzero(blue)[1]
    # the box's -X half is green: seen from the front, the humanoid's right, the image's left;
    # the green left arm is on the image's right, beyond the torso's blue half
    torso_green = gx[gx < SIZE[0] / 2]
    assert len(torso_green) > 100 and len(bx) > 100
    assert torso_green.mean() < bx.mean()


def test_srgb_texels_are_lit_in_linear_light(ctx):
    s = 100  # sRGB 8-bit value
    linear = ((s / 255 + 0.055) / 1.055) ** 2.4
    body, torso = textured_torso(png(np.full((4, 4, 3), s)))
    textured = draw(ctx, body)
    plain = replace(body.materials[torso.material], texture=None,
                    diffuse=(linear, linear, linear))
    body.materials[torso.material] = plain
    untextured = draw(ctx, body)
    assert np.abs(textured.astype(int) - untextured.astype(int)).max() <= 2
    # an sRGB value read as if it were linear would be drawn far brighter
    body.materials[torso.material] = replace(plain, diffuse=(s / 255,) * 3)
    wrong = draw(ctx, body)
    centre = (SIZE[1] // 2, SIZE[0] // 2)
    assert int(wrong[centre][0]) - int(textured[centre][0]) > 30


def test_mask_cuts_where_the_texture_alpha_is_low(ctx):
    half = np.zeros((8, 8, 4))
    half[:4] = (255, 255, 255, 255)  # top half opaque, bottom half alpha 0
    body, torso = textured_torso(png(half), alpha_mode="MASK", alpha_cutoff=0.5)
    img = draw(ctx, body)
    cam = Camera.preset("front", body.bounds(), SIZE[0] / SIZE[1])
    lo, hi = torso.positions.min(axis=0), torso.positions.max(axis=0)
    top, bottom = cam.project(np.array([[0, lo[1] + 0.8 * (hi[1] - lo[1]), hi[2]],
                                        [0, lo[1] + 0.2 * (hi[1] - lo[1]), hi[2]]]), SIZE)
    sky = np.array(BACKGROUND) * 255
    kept, cut = (img[int(p[1]), int(p[0])].astype(int) for p in (top, bottom))
    assert np.abs(kept - sky).max() > 60  # the torso's white, in the ambient light
    assert np.abs(cut - sky).max() < 20  # cut away: the sky behind it


def test_an_untextured_body_is_one_draw_per_pass_as_before():
    data = mesh_data(box_humanoid())
    assert data.ranges == [(0, 3 * sum(len(s.triangles) for s in box_humanoid().segments),
                            -1)] and not data.textures


@pytest.fixture(scope="module")
def michelle(shared_data):
    from snhc.content.gltf import load_avatar

    return load_avatar(shared_data / "avatars" / "Michelle.glb").body


def test_a_real_avatar_draws_its_own_texture(ctx, michelle):
    textured = draw(ctx, michelle)
    flat = draw(ctx, replace(michelle, materials=[replace(m, texture=None)
                                                  for m in michelle.materials]))
    figure = np.any(textured != flat, axis=2)
    assert figure.mean() > 0.05  # the texture changes much of the figure
    # Michelle's trousers are yellow in her texture (the plain material is white)
    r, g, b = np.moveaxis(textured.astype(int), 2, 0)
    assert ((r > b + 30) & (g > b + 20)).sum() > 300
    r, g, b = np.moveaxis(flat.astype(int), 2, 0)
    assert ((r > b + 30) & (g > b + 20)).sum() == 0
