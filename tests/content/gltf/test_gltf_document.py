"""The glTF reader on what the avatars do not show: interleaved (strided), normalised and sparse
accessors, KHR_mesh_quantization, and snhc's own glTF export read back as the same body."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import snhc
from snhc.content.gltf import Document, load_avatar
from snhc.engine.gltf.buffer import BufferBuilder, write_gltf


def small(tmp_path: Path, accessors: list[dict], blob: bytes, views: list[dict]) -> Document:
    doc = {"asset": {"version": "2.0"}, "buffers": [{"byteLength": len(blob), "uri": "b.bin"}],
           "bufferViews": views, "accessors": accessors}
    (tmp_path / "b.bin").write_bytes(blob)
    (tmp_path / "a.gltf").write_text(json.dumps(doc))
    return Document(tmp_path / "a.gltf")


def test_strided_normalised_and_sparse_accessors(tmp_path):
    # two interleaved attributes: a float VEC3 and a normalised ubyte VEC4, 16-byte stride
    rows = np.zeros(3, dtype=[("p", "<f4", 3), ("c", "u1", 4)])
    rows["p"] = [[1, 2, 3], [4, 5, 6], [7, 8, 9]]
    rows["c"] = [[255, 0, 51, 255], [0, 255, 0, 0], [102, 0, 0, 255]]
    sparse_at = np.array([2], "<u2").tobytes() + b"\0\0" + np.array([9.5, 8.5, 7.5],
                                                                     "<f4").tobytes()
    blob = rows.tobytes() + sparse_at
    doc = small(tmp_path, [
        {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
        {"bufferView": 0, "byteOffset": 12, "componentType": 5121, "normalized": True,
         "count": 3, "type": "VEC4"},
        {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
         "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5123},
                    "values": {"bufferView": 2}}},
    ], blob, [{"buffer": 0, "byteLength": 48, "byteStride": 16},
              {"buffer": 0, "byteOffset": 48, "byteLength": 2},
              {"buffer": 0, "byteOffset": 52, "byteLength": 12}])
    np.testing.assert_array_equal(doc.accessor(0), rows["p"])
    np.testing.assert_allclose(doc.accessor(1), rows["c"] / 255.0, rtol=1e-6)
    np.testing.assert_array_equal(doc.accessor(2)[2], [9.5, 8.5, 7.5])
    np.testing.assert_array_equal(doc.accessor(2)[:2], rows["p"][:2])


@pytest.fixture(scope="module")
def exported(tmp_path_factory, shared_data):
    """The built-in avatar exported by snhc as .gltf + .bin, and the body."""
    out = tmp_path_factory.mktemp("export") / "avatar.gltf"
    body = snhc.load_body(None)
    snhc.export_gltf(shared_data / "bap/epfl_1998/applause.bap", body, out)
    return out, body


def test_our_own_export_reads_back_as_the_same_h_anim_body(exported):
    path, body = exported
    avatar = load_avatar(path)
    assert avatar.mapping == "H-Anim names" and not avatar.added
    back = {j.name: j.center for j in avatar.body.joints}
    assert set(back) == {j.name for j in body.joints}
    for joint in body.joints:
        np.testing.assert_allclose(back[joint.name], joint.center, atol=1e-5)
    assert max(avatar.swings.values()) < 1e-3  # already in the default pose: nothing to swing
    lo, hi = avatar.body.bounds()
    np.testing.assert_allclose([lo, hi], body.bounds(), atol=1e-5)


def rewrite(path: Path, out: Path, change) -> Path:
    """The .gltf at `path` with its accessors changed by `change(doc, arrays)`, as a .glb."""
    doc = json.loads(path.read_text())
    source = Document(path)
    arrays = [source.accessor(i) for i in range(len(doc["accessors"]))]
    change(doc, arrays)
    buffer = BufferBuilder()
    for i, values in enumerate(arrays):
        spec = doc["accessors"][i] if i < len(doc["accessors"]) else {}
        buffer.add(values, matrix=spec.get("type") == "MAT4", bounds="min" in spec)
    doc = {k: v for k, v in doc.items() if k not in ("bufferViews", "accessors", "buffers")}
    write_gltf(doc, buffer, out)
    return out


def test_a_second_set_of_weights_is_read_and_folded(exported, tmp_path):
    """JOINTS_1/WEIGHTS_1: each influence split in two halves over both sets reads back as the
    same body."""
    path, body = exported

    def split(doc, arrays):
        for prim in doc["meshes"][0]["primitives"]:
            attrs = prim["attributes"]
            weights = arrays[attrs["WEIGHTS_0"]] / 2
            arrays[attrs["WEIGHTS_0"]] = weights
            arrays.append(weights.copy())
            attrs["WEIGHTS_1"] = len(arrays) - 1
            arrays.append(arrays[attrs["JOINTS_0"]].copy())
            attrs["JOINTS_1"] = len(arrays) - 1

    halves = load_avatar(rewrite(path, tmp_path / "eight.glb", split)).body
    whole = load_avatar(path).body
    for a, b in zip(halves.segments, whole.segments, strict=True):
        np.testing.assert_array_equal(a.skin_joints, b.skin_joints)
        np.testing.assert_allclose(a.skin_weights, b.skin_weights, atol=1e-6)
        np.testing.assert_allclose(a.positions, b.positions, atol=1e-6)


def test_a_textured_avatar_is_not_packed(data_file, tmp_path):
    from snhc.content.errors import SnhcError
    from snhc.content.pack import save_pack

    body = load_avatar(data_file("avatars/CesiumMan.glb")).body
    with pytest.raises(SnhcError, match="does not fit a content pack"):
        save_pack(body, tmp_path / "pack")
    assert not (tmp_path / "pack").exists()


def test_quantised_positions_read_as_the_floats(exported, tmp_path):
    """KHR_mesh_quantization: POSITION as int16 millimetres, the inverse bind matrices scaled
    to match, reads back to the same body within half a millimetre."""
    path, body = exported

    def quantise(doc, arrays):
        for prim in doc["meshes"][0]["primitives"]:
            k = prim["attributes"]["POSITION"]
            arrays[k] = np.rint(arrays[k] * 1000).astype(np.int16)  # mm
        ibm = doc["skins"][0]["inverseBindMatrices"]
        m = arrays[ibm].reshape(-1, 4, 4).transpose(0, 2, 1) @ np.diag([1e-3, 1e-3, 1e-3, 1])
        arrays[ibm] = m.transpose(0, 2, 1).reshape(-1, 16).astype(np.float32)
        doc["extensionsUsed"] = doc["extensionsRequired"] = ["KHR_mesh_quantization"]

    avatar = load_avatar(rewrite(path, tmp_path / "quantised.glb", quantise))
    assert avatar.scale == pytest.approx(1e-3, rel=1e-6)
    lo, hi = avatar.body.bounds()
    np.testing.assert_allclose([lo, hi], body.bounds(), atol=5e-4)
