"""The default avatar: H-Anim default skeleton, closed outward shapes, and an up-to-date pack."""

from __future__ import annotations

import csv
from collections import Counter

import numpy as np
import pytest

from snhc.content.bdp import dumps
from snhc.content.lod import dumps_lods, make_lods
from snhc.content.pack import BODY_FILE, DEFAULT_PACK, LOD_FILE, load_pack
from snhc.tools import make_avatar as ma


@pytest.fixture(scope="module")
def pieces() -> list[ma.Piece]:
    return ma.figure()


def test_skeleton_is_the_hanim_default_table(data_file):
    """Every joint and site of data/spec/hanim_joints.csv, with its parent and default centre."""
    with data_file("spec/hanim_joints.csv").open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    defs = {j.name: j for j in ma.skeleton()}
    assert len(defs) == len(rows) == 99
    for row in rows:
        j = defs[row["name"]]
        assert j.parent == (row["parent"] or None), row["name"]
        assert j.site == (row["type"] == "site")
        assert j.center == tuple(float(v) for v in row["default_center_m"].split())


def test_skeleton_lists_parents_first():
    seen: set[str] = set()
    for j in ma.skeleton():
        assert j.parent is None or j.parent in seen, j.name
        seen.add(j.name)
    assert sum(j.parent is None for j in ma.skeleton()) == 1


def test_default_pack_has_every_standard_joint_at_its_default_centre():
    body = load_pack(DEFAULT_PACK)
    want = {j.name: j for j in ma.skeleton() if not j.site}
    assert sorted(j.name for j in body.joints) == sorted(want)
    for got in body.joints:
        assert np.array_equal(got.center, np.array(want[got.name].center)), got.name
        parent = body.joints[got.parent].name if got.parent >= 0 else None
        assert parent == want[got.name].parent
    for name in ("vl5", "vt6", "vc4", "l_sternoclavicular", "r_acromioclavicular",
                 "l_pinky3", "r_thumb1", "l_metatarsal", "r_eyeball_joint"):
        body.joint_index(name)  # spine, clavicles, hands, feet: all there


def edge_use(triangles: np.ndarray) -> Counter:
    return Counter(map(tuple, np.concatenate(
        [triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]).tolist()))


def signed_volume(positions: np.ndarray, triangles: np.ndarray) -> float:
    p0, p1, p2 = (positions[triangles[:, k]] for k in range(3))
    return float(np.einsum("ij,ij->i", p0, np.cross(p1, p2)).sum() / 6.0)


def test_every_shape_is_closed_and_faces_outward(pieces):
    for piece in pieces:
        for material, mesh in piece.shapes:
            edges = edge_use(mesh.triangles)
            # closed and consistently wound: each directed edge once, its reverse once
            assert all(n == 1 and edges.get((b, a)) == 1 for (a, b), n in edges.items()), piece.name
            assert signed_volume(mesh.positions, mesh.triangles) > 0, (piece.name, material)


def test_segments_follow_hanim_names_and_bindings(pieces):
    joint_of = {p.name: p.joint for p in pieces}
    expected = {
        "pelvis": "sacroiliac", "l5": "vl5", "l1": "vl1", "t10": "vt10", "t6": "vt6",
        "t1": "vt1", "c4": "vc4", "skull": "skullbase", "l_eyeball": "l_eyeball_joint",
        "l_clavicle": "l_sternoclavicular", "r_scapula": "r_acromioclavicular",
        "l_upperarm": "l_shoulder", "r_forearm": "r_elbow", "l_hand": "l_wrist",
        "l_thumb_metacarpal": "l_thumb1", "r_thumb_distal": "r_thumb3",
        "l_index_proximal": "l_index1", "r_middle_middle": "r_middle2",
        "l_pinky_distal": "l_pinky3", "r_thigh": "r_hip", "l_calf": "l_knee",
        "r_hindfoot": "r_ankle", "l_midproximal": "l_subtalar", "r_middistal": "r_midtarsal",
        "l_forefoot": "l_metatarsal",
    }
    for seg, joint in expected.items():
        assert joint_of[seg] == joint
    for side in "lr":  # thumb + four fingers, three phalanges each
        fingers = [p for p in pieces if p.name.startswith(side + "_") and
                   any(f in p.name for f in ("thumb", "index", "middle", "ring", "pinky"))]
        assert len(fingers) == 15
    assert sorted(s for p in pieces for s in p.sites) == sorted(
        j.name for j in ma.skeleton() if j.site)


def test_right_side_mirrors_the_left(pieces):
    by_name = {p.name: p for p in pieces}
    for name, piece in by_name.items():
        if name.startswith("l_"):
            other = by_name["r_" + name[2:]]
            for (_, a), (_, b) in zip(piece.shapes, other.shapes, strict=True):
                assert np.allclose(a.positions * [-1, 1, 1], b.positions)


def test_geometry_hangs_from_its_own_joint(pieces):
    """Each piece reaches its joint (authored in the global frame, inside that joint)."""
    for piece in pieces:
        pts = np.concatenate([m.positions for _, m in piece.shapes])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        centre = ma.CENTRES[piece.joint]
        gap = np.linalg.norm(np.maximum(lo - centre, 0) + np.maximum(centre - hi, 0))
        assert gap < 0.02, piece.name  # the centre is in (or at the edge of) its piece


def test_figure_proportions(pieces):
    pts = np.concatenate([m.positions for p in pieces for _, m in p.shapes])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    assert abs(lo[1]) < 1e-3 and 1.74 < hi[1] < 1.78  # on the floor, about 1.75 m tall
    assert 0.45 < hi[0] - lo[0] < 0.56  # shoulder to shoulder with the arms down
    assert sum(len(m.triangles) for p in pieces for _, m in p.shapes) < 20000


@pytest.mark.slow
def test_committed_files_are_up_to_date(pieces):
    """content/default holds exactly what the tool generates, converted by the pipeline."""
    from snhc.content.convert import convert

    assert ma.WRL_PATH.read_text(encoding="utf-8") == ma.vrml_text(pieces)
    body = convert(ma.WRL_PATH).body
    body.provenance.setdefault("license", ma.LICENCE)
    # BDP text is exact, so equal text means a bit-identical body
    assert dumps(body) == (DEFAULT_PACK / BODY_FILE).read_text(encoding="utf-8")
    # and the levels of detail are the ones made from it at pack time
    assert dumps_lods(body, make_lods(body)) == (DEFAULT_PACK / LOD_FILE).read_text(
        encoding="utf-8")


def test_pipeline_keeps_the_authored_geometry(pieces):
    """The pack (VRML -> convert) holds the shapes as authored, to the file's 0.1 mm."""
    authored = ma.direct_body(pieces)
    packed = load_pack(DEFAULT_PACK)
    by_name = {s.name: s for s in packed.segments}
    assert sorted(by_name) == sorted(s.name for s in authored.segments)
    for seg in authored.segments:
        got = by_name[seg.name]
        assert packed.joints[got.joint].name == authored.joints[seg.joint].name
        assert packed.materials[got.material].name == authored.materials[seg.material].name
        assert np.array_equal(got.triangles, seg.triangles), seg.name
        assert np.abs(got.positions - seg.positions).max() <= 0.5e-4 + 1e-7, seg.name
        assert np.einsum("ij,ij->i", got.normals, seg.normals).min() > 0.99, seg.name


@pytest.mark.slow
def test_build_writes_a_pack(tmp_path, pieces):
    body = ma.build(tmp_path / "a.wrl", tmp_path / "pack")
    assert (tmp_path / "pack" / "manifest.json").is_file()
    assert len(body.joints) == 89 and len(body.segments) >= len(pieces)
