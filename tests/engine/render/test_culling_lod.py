"""Levels of detail and culling in the renderer: what is drawn, at which level, and that the
nearest characters look as they did (engine/render/lod.py, Renderer(lod=, culling=))."""

from __future__ import annotations

import numpy as np
import pytest
from boxbodies import rest_palettes

from snhc.content.pack import DEFAULT_PACK, load_pack
from snhc.engine.render import lod
from snhc.engine.render.camera import Camera
from snhc.engine.render.mesh import closed_surface
from snhc.engine.render.renderer import Renderer

SIZE = (320, 240)


@pytest.fixture(scope="module")
def avatar():
    return load_pack(DEFAULT_PACK)


def in_a_row(body, n: int, spacing: float) -> np.ndarray:
    palettes = rest_palettes(body, n)
    palettes[:, :, 0, 3] = ((np.arange(n) - (n - 1) / 2) * spacing)[:, None]
    return palettes


def not_background(img: np.ndarray) -> np.ndarray:
    return np.abs(img.astype(int) - img[0, 0].astype(int)).max(axis=2) > 3


def differing(a: np.ndarray, b: np.ndarray, levels: int = 16) -> float:
    """The share of pixels that differ by more than `levels` in some channel."""
    return float((np.abs(a.astype(int) - b.astype(int)).max(axis=2) > levels).mean())


@pytest.mark.parametrize("shadows", [False, True])
def test_characters_out_of_view_are_culled_and_the_picture_is_the_same(ctx, avatar, shadows):
    """Nine in a row, the camera on the middle three: only those are drawn in the lit pass;
    with shadows, those beside the view whose shadow falls into it are drawn in the shadow
    pass. Either way the picture is the one drawn without culling, byte for byte."""
    palettes = in_a_row(avatar, 9, 1.2)
    lo, hi = avatar.bounds()
    cam = Camera.preset("front", [lo - (1.2, 0, 0), hi + (1.2, 0, 0)], SIZE[0] / SIZE[1])
    pictures = {}
    for culling in (False, True):
        renderer = Renderer(ctx, SIZE, shadows=shadows, culling=culling)
        mesh = renderer.add_body(avatar)
        query = ctx.query(primitives=True)
        with query:
            renderer.render([(mesh, palettes)], cam)
        pictures[culling] = renderer.read_rgb()
        if culling and not shadows:
            assert renderer.stats.culled == 6 and renderer.stats.characters == [3]
            assert query.primitives == 3 * mesh.num_triangles + 2  # + the floor
        if culling and shadows:  # the light travels toward +x: shadows of those on the left
            assert 0 < renderer.stats.culled < 6
        renderer.release()
    assert np.array_equal(pictures[True], pictures[False])


def test_the_level_follows_the_size_on_screen(ctx, avatar):
    renderer = Renderer(ctx, SIZE, lod=True)
    mesh = renderer.add_body(avatar)
    assert [d.num_triangles for d in mesh.lods] == [1650, 550, 150, 56]
    cam = Camera.preset("three-quarter", avatar.bounds(), SIZE[0] / SIZE[1])
    chosen = []
    for far in (1, 2, 4, 8, 16, 32):
        cam.distance *= 2 if far > 1 else 1
        renderer.render([(mesh, rest_palettes(avatar))], cam)
        chosen.append(renderer.stats.characters.index(1))
    assert chosen[0] == 0 and chosen[-1] == len(mesh.lods)
    assert chosen == sorted(chosen) and len(set(chosen)) >= 4
    assert renderer.stats.shadow_triangles <= renderer.stats.triangles
    renderer.release()


def test_a_close_up_looks_as_it_did(ctx, avatar):
    """One character filling the view is drawn at full detail: the picture with levels of
    detail on differs from the one without only where the shadow is drawn coarser."""
    palettes = rest_palettes(avatar)
    palettes[:, :, :3, :3] = np.eye(3)
    cam = Camera.preset("three-quarter", avatar.bounds(), SIZE[0] / SIZE[1])
    pictures = {}
    for on in (False, True):
        renderer = Renderer(ctx, SIZE, lod=on)
        mesh = renderer.add_body(avatar)
        renderer.render([(mesh, palettes)], cam)
        pictures[on] = renderer.read_rgb()
        if on:
            assert renderer.stats.characters == [1]  # level 0, the full mesh
        renderer.release()
    assert differing(pictures[True], pictures[False]) < 0.005


def test_a_character_further_away_at_its_level_keeps_its_shape(ctx, avatar):
    """At half the image's height the chosen level is a coarser one, lit per vertex: its
    silhouette is the full mesh's within a pixel or so, its colours close (the overlapping
    torso pieces, simplified one by one, show faint bands where they meet)."""
    cam = Camera.preset("three-quarter", avatar.bounds(), SIZE[0] / SIZE[1])
    cam.distance *= 2
    pictures, levels = {}, []
    for on in (False, True):
        renderer = Renderer(ctx, SIZE, lod=on)
        mesh = renderer.add_body(avatar)
        renderer.floor.visible = False
        renderer.render([(mesh, rest_palettes(avatar))], cam)
        pictures[on] = renderer.read_rgb()
        levels.append(renderer.stats.characters.index(1))
        renderer.release()
    assert levels == [0, 1]
    full, coarse = (not_background(pictures[on]) for on in (False, True))
    assert (full & coarse).sum() / (full | coarse).sum() > 0.9
    diff = np.abs(pictures[True].astype(int) - pictures[False].astype(int)).max(axis=2)
    assert diff[full | coarse].mean() < 30


def test_every_skinned_vertex_lies_in_its_characters_box(data_file):
    """BoxMan's seamless skin posed by applause.bap: the box worked out from the palettes
    holds every vertex as the shader skins it."""
    from snhc.content.bap import read_bap
    from snhc.content.convert import convert
    from snhc.engine.pose import ClipBinding, JointGraph, forward_kinematics, skinning_matrices
    from snhc.engine.render.mesh import mesh_data

    body = convert(data_file("x3d/BoxMan.x3d")).body
    graph = JointGraph.from_body(body)
    binding = ClipBinding(read_bap(data_file("bap/epfl_1998/applause.bap")), graph)
    palettes = skinning_matrices(graph, forward_kinematics(graph, binding.sample(
        np.linspace(0, 2, 9)))).astype(np.float32)
    data = mesh_data(body)
    boxes = lod.character_boxes(palettes, data.joint_boxes, data.joint_used)
    v = data.vertices
    skin = np.einsum("vk,nvkij->nvij", v["weights"], palettes[:, v["joints"].astype(int)])
    posed = np.einsum("nvij,vj->nvi", skin[..., :3, :3], v["position"]) + skin[..., :3, 3]
    assert (posed >= boxes[:, None, 0] - 1e-4).all() and (posed <= boxes[:, None, 1] + 1e-4).all()


def test_closed_surfaces_are_told_from_open_or_flipped_ones():
    tetra = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], np.float32)
    faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], np.uint32)
    assert closed_surface(tetra, faces)
    assert not closed_surface(tetra, faces[:3])  # a hole
    assert not closed_surface(tetra, np.r_[faces[:3], faces[3:, ::-1]])  # one face flipped
