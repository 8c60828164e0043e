"""A malformed, compressed or non-humanoid glTF is one line naming the file and what is wrong
(through `snhc info` too), never a traceback; what can be decoded is (WebP textures)."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from snhc.content.errors import SnhcError
from snhc.content.gltf import load_avatar
from snhc.tools.cli import main


def refused(path: Path, capsys) -> str:
    """The one line `snhc info` prints, checked to be that and nothing more."""
    with pytest.raises(SnhcError) as caught:
        load_avatar(path)
    assert main(["info", str(path)]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert str(path) in err and str(caught.value) in err
    return str(caught.value)


def test_the_copy_loads(kaykit):
    assert len(load_avatar(kaykit()).body.joints) == 20


def test_a_cut_short_glb(data_file, tmp_path, capsys):
    cut = tmp_path / "cut.glb"
    cut.write_bytes(data_file("avatars/CesiumMan.glb").read_bytes()[:5000])
    assert "cut short" in refused(cut, capsys)


def test_not_a_gltf_at_all(tmp_path, capsys):
    junk = tmp_path / "junk.vrm"
    junk.write_bytes(b"\x00\x01 not a model" * 10)
    assert "not a glTF (a .glb/.gltf/.vrm file): its JSON does not parse" in refused(junk, capsys)


def test_a_missing_bin_beside_the_gltf(kaykit, tmp_path, capsys):
    path = kaykit()
    (tmp_path / "manny_med_mod.bin").unlink()
    assert "the file 'manny_med_mod.bin' it names is missing" in refused(path, capsys)


def test_a_uri_that_leaves_the_folder(kaykit, capsys):
    def away(doc):
        doc["buffers"][0]["uri"] = "../../etc/passwd"
    assert "leaves the file's folder" in refused(kaykit(away), capsys)


@pytest.mark.parametrize("extension, words", [
    ("EXT_meshopt_compression", "meshopt-compressed, which snhc does not decode: write it "
                                "uncompressed"),
    ("KHR_draco_mesh_compression", "Draco-compressed"),
    ("KHR_texture_basisu", "KTX2/Basis"),
    ("EXT_future_thing", "requires the extension EXT_future_thing, which snhc does not read"),
])
def test_an_extension_snhc_cannot_decode_is_named_with_what_to_do(kaykit, capsys, extension,
                                                                  words):
    def need(doc):
        doc["extensionsUsed"] = doc["extensionsRequired"] = [extension]
    assert words in refused(kaykit(need), capsys)


def test_webp_textures_are_decoded(kaykit, tmp_path):
    from PIL import Image

    Image.open(tmp_path / "mannequin_texture.png").save(tmp_path / "texture.webp", "WEBP")

    def webp(doc):
        doc["extensionsUsed"] = doc["extensionsRequired"] = ["EXT_texture_webp"]
        doc["images"] = [{"uri": "texture.webp", "mimeType": "image/webp"}]
        doc["textures"] = [{"sampler": 0, "extensions": {"EXT_texture_webp": {"source": 0}}}]
    texture = load_avatar(kaykit(webp)).body.materials[0].texture
    assert texture is not None and texture.mime == "image/webp"
    assert Image.open(io.BytesIO(texture.data)).size == Image.open(
        tmp_path / "mannequin_texture.png").size


def test_a_model_without_a_skin(kaykit, capsys):
    def static(doc):
        del doc["skins"]
        for node in doc["nodes"]:
            node.pop("skin", None)
    assert "has no skin: not a rigged avatar" in refused(kaykit(static), capsys)


def test_a_rig_with_no_humanoid_names(kaykit, capsys):
    def bones(doc):
        for i, node in enumerate(doc["nodes"]):
            node["name"] = f"bone{i}"
    text = refused(kaykit(bones), capsys)
    assert "no humanoid rig: none of its 21 joint names (bone0, bone1" in text


def test_a_rig_missing_a_knee(kaykit, capsys):
    def kneeless(doc):
        next(n for n in doc["nodes"] if n["name"] == "lowerleg.l")["name"] = "shin_thing"
    text = refused(kaykit(kneeless), capsys)
    assert "not a whole humanoid rig (KayKit names): no l_knee" in text


@pytest.mark.parametrize("breakage, words", [
    (lambda d: d["accessors"][0].update(count=10**7), "reads past the end of its bufferView"),
    (lambda d: d["nodes"][0].update(children=[3]), "two parents"),
    (lambda d: d["skins"][0].update(joints=[999]), "nodes[999] (a joint of skins[0]) does not "
                                                    "exist"),
    (lambda d: d["asset"].update(version="1.0"), "not a glTF 2.0 file"),
    (lambda d: d["meshes"][0]["primitives"][0].update(indices=999), "accessors[999]"),
])
def test_a_broken_structure_is_one_line(kaykit, capsys, breakage, words):
    assert words in refused(kaykit(breakage), capsys)
