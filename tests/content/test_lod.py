"""Levels of detail (content/lod.py): made from the body's own vertices, kept in body.lod."""

from __future__ import annotations

import json

import numpy as np
import pytest

from snhc.content.errors import ParseError, SnhcError
from snhc.content.lod import dumps_lods, loads_lods, make_lods
from snhc.content.pack import DEFAULT_PACK, LOD_FILE, MANIFEST, load_pack, save_pack


@pytest.fixture(scope="module")
def avatar():
    return load_pack(DEFAULT_PACK)


def triangles(lod) -> int:
    return sum(len(t) for t in lod.triangles)


def test_the_built_in_pack_carries_levels_made_at_pack_time(avatar):
    assert [triangles(lod) for lod in avatar.lods] == [1650, 550, 150, 56]
    errors = [lod.error for lod in avatar.lods]
    assert errors == sorted(errors) and errors[0] > 0
    assert dumps_lods(avatar, make_lods(avatar)) == (DEFAULT_PACK / LOD_FILE).read_text()


def test_a_level_is_triangles_over_the_bodys_own_vertices(avatar):
    for lod in avatar.lods:
        for seg, tri in zip(avatar.segments, lod.triangles, strict=True):
            assert tri.dtype == np.uint32 and tri.shape[1:] == (3,)
            assert len(tri) == 0 or int(tri.max()) < len(seg.positions)


def test_a_skinned_textured_avatar_keeps_its_weights_and_uvs(data_file):
    """CesiumMan's levels index its vertices, so every vertex a level uses keeps its skin
    weights and texture coordinates exactly, and far fewer triangles are drawn."""
    from snhc.content.gltf import load_avatar

    body = load_avatar(data_file("avatars/CesiumMan.glb")).body
    lods = make_lods(body)
    assert len(lods) >= 2
    full = sum(len(s.triangles) for s in body.segments)
    assert triangles(lods[0]) < 0.8 * full and triangles(lods[-1]) < 0.2 * full
    for seg, tri in zip(body.segments, lods[-1].triangles, strict=True):
        assert seg.skin_weights is not None and seg.uvs is not None
        assert len(tri) == 0 or int(tri.max()) < len(seg.positions)


def test_the_levels_file_reads_back_exactly(avatar):
    text = dumps_lods(avatar, avatar.lods)
    back = loads_lods(text.encode(), avatar)
    assert dumps_lods(avatar, back) == text
    assert [lod.error for lod in back] == [lod.error for lod in avatar.lods]


def test_a_pack_made_before_levels_still_loads(avatar, tmp_path):
    """Packs without body.lod (the manifest names none) load as they did, without levels."""
    folder = save_pack(avatar, tmp_path / "old")
    manifest = json.loads((folder / MANIFEST).read_text())
    del manifest["lod"]
    (folder / MANIFEST).write_text(json.dumps(manifest))
    (folder / LOD_FILE).unlink()
    assert load_pack(folder).lods == []


def test_a_broken_levels_file_names_its_line(avatar, tmp_path):
    folder = save_pack(avatar, tmp_path / "p")
    lines = (folder / LOD_FILE).read_text().splitlines()
    row = lines.index("triangles") + 3  # the third triangle of level 1
    lines[row] = "0 0 1 999999"
    (folder / LOD_FILE).write_text("\n".join(lines) + "\n")
    with pytest.raises(ParseError, match=rf"body.lod:{row + 1}:.*out of its segment's range"):
        load_pack(folder)


def test_levels_made_for_another_body_are_refused(avatar, data_file, tmp_path):
    from snhc.content.convert import convert

    nancy = convert(data_file("vrml/nancy_3name3d_v1.2b.wrl")).body
    folder = save_pack(nancy, tmp_path / "nancy")
    (folder / LOD_FILE).write_text(dumps_lods(avatar, avatar.lods))
    with pytest.raises(SnhcError, match="made for another body"):
        load_pack(folder)
