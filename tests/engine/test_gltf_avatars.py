"""glTF export of an avatar: applause on every shared avatar passes the Khronos validator with
no error, keeps the avatar's textures byte for byte with their coordinates, and reads back as
the same body (through snhc's own reader and through pygltflib)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from test_gltf import validate

import snhc
from snhc.content.gltf import load_avatar

pygltflib = pytest.importorskip("pygltflib")

AVATARS = ("Michelle.glb", "Godette_vrm_v4.vrm", "Casual.glb",
           "kaykit_manny/manny_med_mod.gltf", "CesiumMan.glb")


@pytest.fixture(scope="module")
def exported(shared_data, tmp_path_factory):
    """{avatar: (exported .glb, the avatar's body)}."""
    out = tmp_path_factory.mktemp("avatars")
    clip = snhc.read_bap(shared_data / "bap" / "epfl_1998" / "applause.bap")
    files = {}
    for name in AVATARS:
        body = load_avatar(shared_data / "avatars" / name).body
        (path,) = snhc.export_gltf(clip, body, out / f"{Path(name).stem}.glb")
        files[name] = (path, body)
    return files


def test_every_avatar_export_passes_the_validator(exported):
    paths = [path for path, _ in exported.values()]
    for path, report in zip(paths, validate(paths), strict=True):
        assert report["numErrors"] == 0, (path.name, report)
        # Godette's own palette PNG has a feature the validator does not check (as in the VRM)
        codes = {m["code"] for m in report["messages"]}
        assert codes <= {"IMAGE_FEATURES_UNSUPPORTED"}, (path.name, report)


@pytest.mark.parametrize("name", AVATARS)
def test_textures_and_coordinates_are_kept(exported, name):
    path, body = exported[name]
    gltf = pygltflib.GLTF2().load_binary(str(path))
    blob = gltf.binary_blob()
    images = {bytes(blob[v.byteOffset:v.byteOffset + v.byteLength])
              for v in (gltf.bufferViews[i.bufferView] for i in gltf.images)}
    assert images == {m.texture.data for m in body.materials if m.texture is not None}
    for prim in gltf.meshes[0].primitives:
        textured = gltf.materials[prim.material].pbrMetallicRoughness.baseColorTexture
        assert (prim.attributes.TEXCOORD_0 is not None) == (textured is not None)


@pytest.mark.parametrize("name", AVATARS)
def test_the_export_reads_back_as_the_same_body(exported, name):
    path, body = exported[name]
    back = load_avatar(path)
    assert back.mapping == "H-Anim names" and not back.added
    centres = {j.name: j.center for j in back.body.joints}
    for joint in body.joints:
        np.testing.assert_allclose(centres[joint.name], joint.center, atol=1e-5)
    np.testing.assert_allclose(back.body.bounds(), body.bounds(), atol=1e-5)
    assert [m.texture.data if m.texture else None for m in back.body.materials] == \
        [m.texture.data if m.texture else None for m in body.materials]
