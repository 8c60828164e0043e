"""The content pack: folder layout, manifest checks, the built-in pack, and Nancy's pack."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from test_bdp import assert_same_body, sample_body

import snhc.content.pack
from snhc.content.bdp import write_bdp
from snhc.content.errors import SnhcError
from snhc.content.pack import (
    BODY_FILE,
    DEFAULT_PACK,
    LOD_FILE,
    MANIFEST,
    load_pack,
    read_manifest,
    save_pack,
)


def test_save_and_load_a_pack(tmp_path):
    body = sample_body()
    folder = save_pack(body, tmp_path / "nancy")
    assert folder == tmp_path / "nancy"
    assert sorted(p.name for p in folder.iterdir()) == [BODY_FILE, LOD_FILE, MANIFEST]
    for where in (folder, folder / MANIFEST, folder / BODY_FILE):  # all three ways in
        assert_same_body(body, load_pack(where))


def test_manifest_describes_the_body(tmp_path):
    folder = save_pack(sample_body(), tmp_path / "p")
    manifest = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
    assert manifest == read_manifest(folder)
    assert manifest["format"] == "snhc-pack" and manifest["version"] == 1
    assert manifest["body"] == BODY_FILE and manifest["name"] == "Nancy — test"
    assert manifest["lod"] == LOD_FILE
    assert (manifest["joints"], manifest["segments"], manifest["materials"]) == (3, 3, 2)
    assert (manifest["vertices"], manifest["triangles"], manifest["skinned"]) == (9, 5, True)
    assert manifest["metres_per_unit"] == 0.001
    assert manifest["provenance"]["license"].startswith("Copyright (c) 1997")


def test_stale_manifest_is_refused(tmp_path):
    folder = save_pack(sample_body(), tmp_path / "p")
    smaller = sample_body()
    smaller.segments.pop()
    write_bdp(smaller, folder / BODY_FILE)  # the BDP changed behind the manifest's back
    with pytest.raises(SnhcError, match="segments 2 \\(manifest: 3\\)"):
        load_pack(folder)


@pytest.mark.parametrize(
    "manifest, message",
    [
        (None, "not a content pack"),
        ("{", "not a valid manifest"),
        ('{"format": "zip"}', "format is not 'snhc-pack'"),
        ('{"format": "snhc-pack", "version": 9, "body": "body.bdp"}', "pack version 9"),
        ('{"format": "snhc-pack", "version": 1, "body": "gone.bdp"}', "gone.bdp.*missing"),
    ],
)
def test_broken_packs_raise_clear_errors(tmp_path, manifest, message):
    folder = tmp_path / "p"
    folder.mkdir()
    if manifest is not None:
        (folder / MANIFEST).write_text(manifest, encoding="utf-8")
    with pytest.raises(SnhcError, match=message):
        load_pack(folder)


def test_pack_path_that_is_a_file_is_refused(tmp_path):
    (tmp_path / "x").write_text("hello")
    with pytest.raises(SnhcError, match="is a file"):
        save_pack(sample_body(), tmp_path / "x")
    with pytest.raises(SnhcError, match="no such BDP"):
        load_pack(tmp_path / "missing.bdp")
    with pytest.raises(SnhcError, match="x/pack: .*/x is a file, not a folder"):
        save_pack(sample_body(), tmp_path / "x" / "pack")  # a folder inside a file
    with pytest.raises(SnhcError, match="no such pack folder or file"):
        load_pack(tmp_path / "nowhere")


def test_default_pack_ships_inside_the_content_package():
    assert DEFAULT_PACK.resolve().is_relative_to(Path(snhc.content.pack.__file__).resolve().parent)
    body = load_pack(DEFAULT_PACK)
    manifest = read_manifest(DEFAULT_PACK)
    assert manifest["name"] == body.name == "snhc default avatar"
    assert body.joints[0].name == "HumanoidRoot" and len(body.joints) == 89
    assert body.metres_per_unit == 1.0
    lo, hi = body.bounds()
    assert abs(lo[1]) < 0.002 and 1.74 < hi[1] < 1.78  # stands on y = 0, about 1.75 m tall
    assert manifest["triangles"] < 20000
    assert "MIT" in body.provenance["license"]


def test_nancy_pack_round_trips(data_file, tmp_path):
    from snhc.content.convert import convert

    body = convert(data_file("vrml/nancy_3name3d_v1.2b.wrl")).body
    back = load_pack(save_pack(body, tmp_path / "nancy"))
    assert_same_body(body, back)
    assert (len(back.joints), len(back.segments)) == (17, 16)
    assert back.provenance["author"] == "Cindy Ballreich"
    skull = back.segments[[s.name for s in back.segments].index("skull")]
    assert back.joints[skull.joint].name == "skullbase"
    assert np.allclose(back.joints[skull.joint].center, [0, 1.54, -0.0409])


def _point_body_at(folder: Path, name: str) -> None:
    manifest = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
    manifest["body"] = name
    (folder / MANIFEST).write_text(json.dumps(manifest), encoding="utf-8")


@pytest.mark.parametrize("name", ["/etc/passwd", "../other/body.bdp", "/proc/self/mem",
                                  "sub/../../other/body.bdp"])
def test_body_file_must_lie_inside_the_pack(tmp_path, name):
    save_pack(sample_body(), tmp_path / "other")
    folder = save_pack(sample_body(), tmp_path / "p")
    _point_body_at(folder, name)
    with pytest.raises(SnhcError, match="it leaves the pack folder"):
        load_pack(folder)


def test_body_file_name_with_a_nul_byte_is_one_line(tmp_path):
    folder = save_pack(sample_body(), tmp_path / "p")
    _point_body_at(folder, "body\u0000.bdp")
    with pytest.raises(SnhcError, match="bad body file name .*embedded null byte"):
        load_pack(folder)


def test_body_file_linked_out_of_the_pack_is_refused(tmp_path):
    other = save_pack(sample_body(), tmp_path / "other")
    folder = save_pack(sample_body(), tmp_path / "p")
    (folder / BODY_FILE).unlink()
    (folder / BODY_FILE).symlink_to(other / BODY_FILE)
    with pytest.raises(SnhcError, match="leaves the pack folder"):
        load_pack(folder)


def test_manifest_linked_out_of_the_pack_is_refused(tmp_path):
    other = save_pack(sample_body(), tmp_path / "other")
    folder = tmp_path / "p"
    folder.mkdir()
    (folder / MANIFEST).symlink_to(other / MANIFEST)
    with pytest.raises(SnhcError, match="refused manifest 'manifest.json': it leaves the pack"):
        load_pack(folder)


def test_pack_reached_through_a_linked_folder_loads(tmp_path):
    save_pack(sample_body(), tmp_path / "real")
    (tmp_path / "link").symlink_to(tmp_path / "real")
    assert_same_body(sample_body(), load_pack(tmp_path / "link"))


def test_deeply_nested_or_unreadable_manifest_is_one_line(tmp_path, monkeypatch):
    folder = tmp_path / "p"
    folder.mkdir()
    (folder / MANIFEST).write_text("[" * 100_000)
    with pytest.raises(SnhcError, match="nested too deeply"):
        read_manifest(folder)

    def refuse(self, *args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(Path, "read_text", refuse)
    with pytest.raises(SnhcError, match="manifest.json: cannot read: Permission denied"):
        read_manifest(folder)


def test_a_folder_that_is_not_a_pack_is_not_overwritten(tmp_path):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / MANIFEST).write_text('{"mine": true}')
    with pytest.raises(SnhcError, match="not a content pack: not overwritten"):
        save_pack(sample_body(), folder)
    assert (folder / MANIFEST).read_text() == '{"mine": true}'
    save_pack(sample_body(), folder, force=True)  # unless asked
    assert snhc.content.pack.is_pack(folder)
    save_pack(sample_body(), folder)  # a pack is replaced without asking
    assert_same_body(sample_body(), load_pack(folder))
