"""`convert(path)`: every real model converts; report, provenance and errors."""

from __future__ import annotations

import gzip
import os
from pathlib import Path

import numpy as np
import pytest

from snhc.content.convert import convert
from snhc.content.errors import SnhcError

_DATA = Path(
    os.environ.get("SNHC_SHARED_DATA", Path(__file__).resolve().parents[3] / "shared" / "data")
)
MODELS = sorted(
    str(p.relative_to(_DATA))
    for sub in ("vrml", "x3d")
    for p in (_DATA / sub).rglob("*")
    if p.suffix in (".wrl", ".x3d")
)
FW = "vrml/freewrl_hanim/"


@pytest.mark.slow
@pytest.mark.parametrize("rel", MODELS or ["vrml/nancy_3name3d_v1.2b.wrl"])
def test_every_model_converts(converted, rel):
    conv = converted(rel)
    body, stats = conv.body, conv.stats
    assert body.joints and body.joints[0].parent == -1
    assert all(0 <= j.parent < i for i, j in enumerate(body.joints) if i)  # parents first
    assert stats["vertices"] == sum(len(s.positions) for s in body.segments)
    assert stats["triangles"] == sum(len(s.triangles) for s in body.segments)
    for seg in body.segments:
        assert seg.positions.dtype == np.float32 and seg.triangles.dtype == np.uint32
        assert len(seg.normals) == len(seg.positions)
        assert len(seg.face_normals) == len(seg.triangles)
        if len(seg.triangles):
            assert seg.triangles.max() < len(seg.positions)
            assert np.allclose(np.linalg.norm(seg.face_normals, axis=1), 1, atol=1e-4)
        assert 0 <= seg.material < len(body.materials)
    assert body.provenance["source"] == Path(rel).name
    assert stats["fit_scale"] > 0


@pytest.mark.parametrize(
    "name",
    [
        "SphereMan_1.1",
        "dork-extern",
        "dork-proto",
        "joe_1.1",
        "joe_ss_1.1",
        "nana_1.1",
        "nana_ss_1.1",
        "surprise",
    ],
)
def test_gzipped_original_equals_its_decompressed_copy(converted, data_file, name):
    assert data_file(f"{FW}{name}.wrl").read_bytes()[:2] == b"\x1f\x8b"
    a, b = converted(f"{FW}{name}.wrl"), converted(f"{FW}decompressed/{name}.wrl")
    assert {k: v for k, v in a.stats.items() if not k.endswith("_s")} == {
        k: v for k, v in b.stats.items() if not k.endswith("_s")
    }
    assert np.array_equal(a.body.centers, b.body.centers)
    assert a.body.provenance["copyright"] == b.body.provenance["copyright"]


def test_provenance_quotes_the_files_rights(converted):
    nancy = converted("vrml/nancy_3name3d_v1.2b.wrl").body.provenance
    assert "3Name3D" in nancy["copyright"] and nancy["author"] == "Cindy Ballreich"
    assert converted("vrml/nancy_3name3d_v1.2b.wrl").body.name == "Nancy V1.2b"
    assert nancy["usage"].startswith("Noncommercial usage is ok")
    joe = converted(FW + "joe_1.1.wrl").body.provenance
    assert "copyright LIG/EPFL" in joe["copyright"]  # from the header comment block
    assert joe["usage"] == "Do not Remove those lines - Do not use in a commercial way"
    dilbert = converted(FW + "dilbert_005.wrl").body.provenance
    assert "Copyright 1997 Protozoa Inc." in dilbert["copyright"]  # WorldInfo info text
    # a heading line ending in ':' is kept with the terms on the line after it
    assert "HANIM 1.1 Scene Graph Copyright: Just don't sell it for $$$..." in dilbert["copyright"]
    boxman = converted("x3d/BoxMan.x3d").body.provenance
    assert boxman["copyright"] == "(C) 2000 James Smith - james@vapourtech.com"
    assert boxman["license"] == "../license.html"


def test_report_counts_and_names(converted):
    conv = converted("x3d/BoxMan.x3d")
    assert conv.mapped == {"humanoid_root": "HumanoidRoot"}
    assert conv.stats["skinned"] == 4 and conv.stats["sites"] == 5
    assert conv.stats["skipped_IndexedLineSet"] == 1  # the SkinLines wireframe
    assert conv.body.name == "BoxMan"  # humanoidVersion=2.0 is a spec version: the file stem
    assert conv.stats["height"] == pytest.approx(
        conv.body.bounds()[1, 1] - conv.body.bounds()[0, 1]
    )


def test_progress_is_reported(data_file):
    seen: list[str] = []
    convert(data_file("vrml/nancy_3name3d_v1.2b.wrl"), progress=seen.append)
    assert seen[0].startswith("parsing nancy_3name3d_v1.2b.wrl") and len(seen) >= 2


def test_missing_file_and_bad_input_are_user_errors(tmp_path):
    with pytest.raises(SnhcError, match="no such file"):
        convert(tmp_path / "nobody.wrl")
    with pytest.raises(SnhcError, match="is a folder"):
        convert(tmp_path)
    empty = tmp_path / "empty.wrl.gz"
    with gzip.open(empty, "wt") as fh:
        fh.write("#VRML V2.0 utf8\nGroup {}\n")
    with pytest.raises(SnhcError, match="no H-Anim humanoid"):
        convert(empty)
