"""H-Anim extraction on the real models: counts, centres and geometry read from the files.

Every number asserted here was read from the model files themselves (their DEF'd Joint and
Segment nodes, `center`/`translation` fields and coordinates), not from this converter.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import snhc.content.hanim.skin
import snhc.content.hanim.walk
from snhc.content.convert import convert
from snhc.content.errors import ParseError, SnhcError
from snhc.content.hanim import extract, rotation_matrix
from snhc.content.vrml import parse_string

NANCY = "vrml/nancy_3name3d_v1.2b.wrl"
NANCY_XJ3D = "vrml/NancyPrototypes_xj3d.wrl"
NANCY_FREEWRL = "vrml/freewrl_hanim/nancy_h-anim.wrl"
FW = "vrml/freewrl_hanim/"

# (model, joints, segments) counted from the files' DEF'd Joint and Segment nodes.
COUNTS = [
    (NANCY, 17, 16),
    (NANCY_XJ3D, 17, 16),
    (NANCY_FREEWRL, 17, 16),
    (FW + "joe_1.1.wrl", 77, 47),
    (FW + "joe_ss_1.1.wrl", 77, 47),
    (FW + "nana_1.1.wrl", 77, 47),
    (FW + "nana_ss_1.1.wrl", 77, 47),
    (FW + "SphereMan_1.1.wrl", 77, 76),
    (FW + "surprise.wrl", 47, 17),
    (FW + "dork-proto.wrl", 41, 40),
    (FW + "dork-extern.wrl", 41, 40),
    ("x3d/NancyNativeTags.x3d", 17, 16),
    ("x3d/BoxMan.x3d", 17, 17),
]


@pytest.fixture(scope="session")
def model(converted):
    """`model(rel)` → Conversion (the shared, session-cached `converted`)."""
    return converted


def _joint(body, name):
    return body.joints[body.joint_index(name)]


def _segment(body, name):
    return next(s for s in body.segments if s.name == name)


@pytest.mark.parametrize(("rel", "joints", "segments"), COUNTS)
def test_joint_and_segment_counts(model, rel, joints, segments):
    conv = model(rel)
    assert conv.stats["joints"] == len(conv.body.joints) == joints
    assert conv.stats["segments"] == segments
    assert conv.stats["joint_nodes"] == joints  # nothing left outside the skeleton
    assert len({j.name for j in conv.body.joints}) == joints
    assert conv.body.joints[0].name == "HumanoidRoot" and conv.body.joints[0].parent == -1


def test_dilbert_declares_79_joints_but_its_humanoid_uses_17(model):
    # dilbert_005 DEFs 79 Joint and 79 Segment nodes, but 62 joints and 64 segments are empty
    # placeholders (`DEF hanim_vl4 Joint {}    # NotIncluded`) in a Group outside the humanoid.
    conv = model(FW + "dilbert_005.wrl")
    assert conv.stats["joint_nodes"] == 79 and conv.stats["segment_nodes"] == 79
    assert conv.stats["joints"] == 17 and conv.stats["segments"] == 15
    assert any("62 of the file's 79 Joint nodes" in w for w in map(str, conv.diagnostics))
    assert "vl4" not in {j.name for j in conv.body.joints}
    # `center 0.00 1.4598 0` on hanim_skullbase, which hangs from vc7 in this file
    skull = _joint(conv.body, "skullbase")
    assert np.allclose(skull.center, [0, 1.4598, 0])
    assert conv.body.joints[skull.parent].name == "vc7"
    assert conv.mapped["l_upperleg"] == "l_thigh" and conv.mapped["r_lowerleg"] == "r_calf"


def test_nancy_centres_parents_and_the_misnamed_segment(model):
    body = model(NANCY).body
    expect = {
        "HumanoidRoot": (-0.00405, 0.855, -0.000113),
        "l_hip": (0.122, 0.888271, -0.0693267),
        "r_knee": (-0.0699, 0.51, -0.0166),
        "vl1": (-0.00405, 1.07, -0.0275),
        "r_shoulder": (-0.167, 1.36, -0.0458),
        "l_wrist": (0.213, 0.811, -0.0338),
        "skullbase": (0, 1.54, -0.0409),
    }
    for name, centre in expect.items():
        assert np.allclose(_joint(body, name).center, centre), name
    parent = {j.name: body.joints[j.parent].name for j in body.joints if j.parent >= 0}
    assert parent["vl1"] == "HumanoidRoot" and parent["l_shoulder"] == "vl1"
    assert parent["vc4"] == "vl1" and parent["skullbase"] == "vc4"
    # DEF hanim_c7 carries name "l1": the name field wins and the report says so.
    names = {s.name for s in body.segments}
    assert "l1" in names and "c7" not in names
    assert body.joints[_segment(body, "l1").joint].name == "vl1"
    assert any("hanim_c7" in w and "'l1'" in w for w in map(str, model(NANCY).diagnostics))


def test_nancy_pelvis_bounds_are_the_files_coordinates(model):
    # hanim_pelvis has no Transform: its bounds are the extremes of its `point` list
    # (x 0.169 / -0.167, y 0.812 / 1.08, z -0.146 / 0.0513 in the file).
    pelvis = _segment(model(NANCY).body, "pelvis")
    assert np.allclose(pelvis.positions.min(axis=0), [-0.167, 0.812, -0.146], atol=1e-6)
    assert np.allclose(pelvis.positions.max(axis=0), [0.169, 1.08, 0.0513], atol=1e-6)
    assert len(pelvis.triangles) > 0
    assert np.allclose(np.linalg.norm(pelvis.normals, axis=1), 1, atol=1e-5)


@pytest.mark.parametrize("rel", [NANCY_XJ3D, NANCY_FREEWRL, "x3d/NancyNativeTags.x3d"])
def test_nancy_copies_share_skeleton_and_legs(model, rel):
    a, b = model(NANCY).body, model(rel).body
    assert [j.name for j in a.joints] == [j.name for j in b.joints]
    assert np.allclose(a.centers, b.centers)
    assert np.array_equal(a.parents, b.parents)
    for name in ("pelvis", "l_thigh", "r_calf", "l_hindfoot", "skull"):
        assert np.allclose(_segment(a, name).positions, _segment(b, name).positions)


def test_nancy_native_tags_arm_follows_its_adjust_transform(model):
    # l_upperarm sits in `DEF l_upperarm_adjust Transform`, with the same center (0.182 1.22
    # -0.047) and rotation (1 0 0 0.119) in both files but translation `0 0.0004203 -0.01665`
    # in the VRML original and `0.167 1.36 -0.0518` in NancyNativeTags.x3d. An X3D viewer
    # therefore shows that arm shifted by the difference; the converter puts it there too and
    # warns that it lies far from l_shoulder.
    vrml = _segment(model(NANCY).body, "l_upperarm").positions.astype(float)
    x3d = model("x3d/NancyNativeTags.x3d")
    moved = _segment(x3d.body, "l_upperarm").positions.astype(float)
    shift = np.array([0.167, 1.36, -0.0518]) - np.array([0, 0.0004203, -0.01665])
    assert np.allclose(moved - vrml, shift, atol=1e-6)
    assert any("'l_upperarm' lies" in w for w in map(str, x3d.diagnostics))
    # and the VRML arm is the file's points turned by 0.119 rad about x through the center
    c, angle = np.array([0.182, 1.22, -0.047]), 0.119
    rx = np.array(
        [[1, 0, 0], [0, math.cos(angle), -math.sin(angle)], [0, math.sin(angle), math.cos(angle)]]
    )
    first = (np.array([0.174, 1.37, -0.0625]) - c) @ rx.T + c + [0, 0.0004203, -0.01665]
    assert np.min(np.linalg.norm(vrml - first, axis=1)) < 1e-6


def test_sphereman_relative_translations_give_joes_global_centres(model):
    # SphereMan writes each joint's offset from its parent in `translation`; joe writes the
    # global `center`. Both are the EPFL StandardBody: every centre agrees (to the files'
    # 6 decimals), e.g. l_knee = (0.094239 -0.127174+1.063043 0.004348) + (-0.004842 ...).
    sphere, joe = model(FW + "SphereMan_1.1.wrl").body, model(FW + "joe_1.1.wrl").body
    assert [j.name for j in sphere.joints] == [j.name for j in joe.joints]
    assert np.abs(sphere.centers - joe.centers).max() < 2e-6
    assert np.allclose(_joint(joe, "l_knee").center, [0.089397, 0.472023, -0.031010])
    assert np.allclose(_joint(joe, "r_elbow").center, [-0.206933, 1.166360, -0.023030])


def test_sphereman_spheres_sit_on_their_joints(model):
    # Every SphereMan segment is a `Sphere { radius 0.02 }` (46 of them) or `radius 0.01`
    # (30) at its joint's origin.
    body = model(FW + "SphereMan_1.1.wrl").body
    diameters = []
    for seg in body.segments:
        lo, hi = seg.positions.min(axis=0), seg.positions.max(axis=0)
        assert np.allclose((lo + hi) / 2, body.joints[seg.joint].center, atol=1e-6), seg.name
        assert np.allclose(hi - lo, (hi - lo)[0], atol=1e-6)
        diameters.append(round(float(hi[0] - lo[0]), 6))
    assert diameters.count(0.04) == 46 and diameters.count(0.02) == 30
    mapped = model(FW + "SphereMan_1.1.wrl").mapped
    assert mapped["l_clavicule"] == "l_clavicle" and mapped["r_middistral"] == "r_middistal"


def test_inline_only_models_keep_their_empty_segments(model):
    # joe, nana and surprise Inline their geometry from BParts/lod0/*.wrl, which is not
    # shipped: the segments exist (bound to their joints) with no triangles, and it is said.
    conv = model(FW + "surprise.wrl")
    assert conv.stats["vertices"] == 0 and len(conv.body.segments) == 17
    assert any("17 Inline file(s) not found" in w for w in map(str, conv.diagnostics))
    assert np.allclose(_joint(conv.body, "vc4").center, [0.000008, 1.089373, 1.362155])


def test_dork_externproto_matches_dork_proto(model):
    proto, extern = model(FW + "dork-proto.wrl"), model(FW + "dork-extern.wrl")
    assert np.array_equal(proto.body.centers, extern.body.centers)
    for a, b in zip(proto.body.segments, extern.body.segments, strict=True):
        assert a.name == b.name and np.array_equal(a.positions, b.positions)
    # the root is written `name "hanim_HumanoidRoot"` in dork
    assert proto.mapped == {"hanim_HumanoidRoot": "HumanoidRoot"}
    assert _joint(proto.body, "HumanoidRoot").source_name == "hanim_HumanoidRoot"
    assert np.allclose(_joint(proto.body, "l_shoulder").center, [0.225, 1.55, 0])
    assert np.allclose(_joint(proto.body, "l_knee").center, [0.13, 0.5, 0])
    # skull: Sphere radius 0.12 in `hanim_skull_pos Transform { translation 0 1.74 0 }`
    skull = _segment(proto.body, "skull")
    assert skull.positions[:, 1].max() == pytest.approx(1.86, abs=1e-6)


def test_dilbert_lod_and_nested_transforms_place_the_thigh(model):
    # l_upperleg: LOD level 0 = Transform {translation 0 0.88 0 scale .38 .38 .38} holding
    # Transform {translation .26 0 0 rotation .829 .527 -.190 .087} holding coord17, whose
    # first point is 8.57997e-09 -1.03848 0.224226.
    thigh = _segment(model(FW + "dilbert_005.wrl").body, "l_thigh")
    p = np.array([8.57997e-09, -1.03848, 0.224226])
    inner = rotation_matrix((0.829, 0.527, -0.190, 0.087)) @ p + [0.26, 0, 0]
    expect = 0.38 * inner + [0, 0.88, 0]
    assert np.min(np.linalg.norm(thigh.positions - expect, axis=1)) < 1e-6
    # LOD level 1 (USE of the same Transform) is not added a second time
    assert len(thigh.positions) <= 48


def _boxman_skin(path):
    """The skin coordinates and per-joint weights as written in BoxMan.x3d."""
    root = ET.parse(path).getroot()
    coord = next(e for e in root.iter("Coordinate") if e.get("DEF") == "SKINCOORD")
    points = np.array(coord.get("point").split(), float).reshape(-1, 3)
    weights = {}
    for e in root.iter("HAnimJoint"):
        if e.get("skinCoordIndex"):
            idx = [int(v) for v in e.get("skinCoordIndex").split()]
            w = [float(v) for v in e.get("skinCoordWeight").split()]
            weights[e.get("name")] = dict(zip(idx, w, strict=True))
    return points, weights


def test_boxman_seamless_skin_keeps_the_files_weights(model, data_file):
    conv = model("x3d/BoxMan.x3d")
    body = conv.body
    assert conv.mapped["humanoid_root"] == "HumanoidRoot"
    assert np.allclose(_joint(body, "HumanoidRoot").center, [0, 0.9723, -0.0728])
    assert np.allclose(_joint(body, "l_knee").center, [0.0956, 0.5095, -0.0036])
    skins = [s for s in body.segments if s.skin_joints is not None]
    assert len(skins) == 4  # TrouserSkin, ShoeSkin, ShirtSkin, HeadHandsFleshToneSkin
    points, weights = _boxman_skin(data_file("x3d/BoxMan.x3d"))
    names = [j.name if j.name != "HumanoidRoot" else "humanoid_root" for j in body.joints]
    checked = 0
    for seg in skins:
        assert np.allclose(seg.skin_weights.sum(axis=1), 1, atol=1e-6)
        for pos, sj, sw in zip(seg.positions, seg.skin_joints, seg.skin_weights, strict=True):
            src = int(np.argmin(np.linalg.norm(points - pos, axis=1)))
            written = {n: w[src] for n, w in weights.items() if src in w}
            total = sum(written.values())
            got = {names[j]: float(w) for j, w in zip(sj, sw, strict=True) if w > 0}
            assert got.keys() == written.keys()
            for n, w in written.items():
                assert got[n] == pytest.approx(w / total, abs=1e-6)
            checked += 1
    assert checked > 100
    # point 36 is shared by l_hip and l_knee with weight 0.5 each
    assert weights["l_hip"][36] == 0.5 and weights["l_knee"][36] == 0.5


def test_boxman_skin_in_small_blocks_is_the_same_and_a_huge_skin_is_refused(
    model, data_file, monkeypatch
):

    whole = [s for s in model("x3d/BoxMan.x3d").body.segments if s.skin_joints is not None]
    monkeypatch.setattr(snhc.content.hanim.skin, "_SKIN_BLOCK", 17 * 10)  # 10 points a block
    blocks = [s for s in convert(data_file("x3d/BoxMan.x3d")).body.segments
              if s.skin_joints is not None]
    for a, b in zip(whole, blocks, strict=True):
        assert np.array_equal(a.skin_joints, b.skin_joints)
        assert np.array_equal(a.skin_weights, b.skin_weights)
    monkeypatch.setattr(snhc.content.hanim.skin, "MAX_SKIN_CELLS", 224 * 17 - 1)
    with pytest.raises(ParseError, match="skin of 224 points and 17 joints is too large") as err:
        convert(data_file("x3d/BoxMan.x3d"))
    assert err.value.line == 188  # <Coordinate DEF='SKINCOORD' ...>


MINI = """#VRML V2.0 utf8
PROTO Joint [ exposedField SFString name "" exposedField SFVec3f center 0 0 0
  exposedField SFVec3f translation 0 0 0 exposedField MFNode children [] ]
  { Transform { center IS center translation IS translation children IS children } }
PROTO Segment [ exposedField SFString name "" exposedField MFNode children [] ]
  { Group { children IS children } }
DEF hanim_HumanoidRoot Joint { name "humanoidroot" center 0 1 0 children [
  DEF hanim_sacroiliac Joint { center 0 1.1 0 children [
    Segment { name "l_upperleg" children Transform { translation 0 2 0 children Shape {
      geometry IndexedFaceSet {
        coord Coordinate { point [0 0 0, 2 0 0, 2 1 0, 1 1 0, 1 2 0, 0 2 0] }
                                coordIndex [0 1 2 3 4 5 -1] } } } }
    Shape { geometry Box { size 0.1 0.1 0.1 } }
  ] }
  DEF odd_joint Joint { name "tail" }
] }
"""


def test_small_file_names_binding_and_loose_geometry():
    conv = extract(parse_string(MINI, "mini.wrl"))
    body = conv.body
    assert [j.name for j in body.joints] == ["HumanoidRoot", "sacroiliac", "tail"]
    assert conv.mapped == {
        "humanoidroot": "HumanoidRoot",
        "hanim_sacroiliac": "sacroiliac",  # no name field: the DEF name is used
        "l_upperleg": "l_thigh",
    }
    assert any("'tail'" in w and "no standard" in w for w in map(str, conv.diagnostics))
    assert any("no Humanoid node" in w for w in map(str, conv.diagnostics))
    thigh = _segment(body, "l_thigh")
    assert body.joints[thigh.joint].name == "sacroiliac"  # bound where the file puts it
    assert any("'l_thigh' hangs from 'sacroiliac'" in w and "'l_hip'" in w
               for w in map(str, conv.diagnostics))
    assert len(thigh.triangles) == 4  # the concave L hexagon
    assert np.allclose(thigh.positions[:, 1].min(), 2.0)
    loose = _segment(body, "sacroiliac_geometry")  # the Box directly under the joint
    assert body.joints[loose.joint].name == "sacroiliac"


@pytest.mark.parametrize(
    ("old", "new", "where"),
    [  # finite numbers whose product overflows: a located error, not a numpy exception
        ('name "tail"', 'name "tail" children Transform { scale 1e300 1e300 1e300 '
         "children Shape { geometry Box { size 1e300 1e300 1e300 } } }", "Shape"),
        ('name "tail"', 'name "tail" translation 1e308 0 0 center 1e308 0 0', "Joint"),
    ],
)
def test_overflowing_transforms_are_a_parse_error(old, new, where):
    text = MINI.replace(old, new)
    with pytest.raises(ParseError, match=f"{where}: coordinates overflow") as err:
        extract(parse_string(text, "big.wrl"))
    assert err.value.file == "big.wrl" and err.value.line > 1 and err.value.column > 1


def _doubling(levels: int, leaf: str) -> str:
    """A humanoid whose sacrum holds 2**levels copies of `leaf` through USE of USE."""
    defs = " ".join(f"DEF G{i} Group {{ children [ USE G{i - 1} USE G{i - 1} ] }}"
                    for i in range(1, levels + 1))
    return (MINI.split("DEF hanim_HumanoidRoot")[0]
            + f"Switch {{ choice [ DEF G0 {leaf} {defs} ] }}\n"
            + f'Joint {{ name "HumanoidRoot" children Segment {{ children USE G{levels} }} }}\n')


@pytest.mark.parametrize(
    ("limit", "value", "leaf", "words"),
    [
        ("MAX_SHAPES", 100, "Shape { geometry Box {} }", "more than 100 shapes"),
        ("MAX_VISITS", 1000, "Group {}", "more than 1,000 nodes through USE"),
    ],
)
def test_exponential_use_trees_stop_at_a_limit(monkeypatch, limit, value, leaf, words):

    monkeypatch.setattr(snhc.content.hanim.walk, limit, value)
    text = _doubling(40, leaf)  # 2**40 copies: without the limit this never ends
    with pytest.raises(ParseError, match=words) as err:
        extract(parse_string(text, "dag.wrl"))
    assert err.value.file == "dag.wrl" and err.value.line > 1
    body = extract(parse_string(_doubling(4, leaf), "dag.wrl")).body  # 16 copies are fine
    assert sum(len(s.triangles) for s in body.segments) == (16 * 12 if "Box" in leaf else 0)


def test_a_file_without_a_humanoid_is_an_error():
    with pytest.raises(SnhcError, match="no H-Anim humanoid"):
        extract(parse_string("#VRML V2.0 utf8\nShape { geometry Box {} }", "box.wrl"))


def test_standard_names_match_the_hanim_joint_table(data_file):
    import csv

    from snhc.content.names import STANDARD_JOINTS, STANDARD_SITES

    with data_file("spec/hanim_joints.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    joints = {r["name"] for r in rows if r["type"] == "joint"}
    sites = {r["name"] for r in rows if r["type"] == "site"}
    assert len(joints) == 89 and joints <= STANDARD_JOINTS
    assert sites <= STANDARD_SITES
    assert not STANDARD_JOINTS & STANDARD_SITES


@pytest.mark.parametrize(
    ("written", "standard"),
    [
        ("HumanoidRoot", "HumanoidRoot"),
        ("humanoid_root", "HumanoidRoot"),  # HAnim 200x / X3D (BoxMan, NancyNativeTags)
        ("hanim_HumanoidRoot", "HumanoidRoot"),  # dork's name field
        ("hanim_l_knee", "l_knee"),  # a Visage-style DEF name
        ("L_Shoulder", "l_shoulder"),
        ("l_talocrural", "l_ankle"),  # ISO 19774
        ("r_radiocarpal", "r_wrist"),
        ("tail", None),
    ],
)
def test_joint_name_resolution(written, standard):
    from snhc.content.names import standard_joint_name

    assert standard_joint_name(written) == standard


def test_segment_name_resolution():
    from snhc.content.names import segment_joint, standard_segment_name

    assert standard_segment_name("l_upperleg") == "l_thigh"  # Dilbert
    assert standard_segment_name("r_clavicule") == "r_clavicle"  # EPFL
    assert standard_segment_name("hanim_c7") == "c7"
    assert standard_segment_name("sacrum") == "sacrum"  # HAnim 200x root segment
    assert segment_joint("l1") == "vl1" and segment_joint("l_index_distal") == "l_index3"
    assert segment_joint("r_forefoot") == "r_metatarsal"


def test_dilbert_explicit_normals_agree_with_rewound_faces(model):
    # Dilbert gives its own Normal nodes (with normalIndex) and 4 of its shapes are
    # `ccw FALSE`: after re-winding, the author's normals and our face normals must agree.
    body = model(FW + "dilbert_005.wrl").body
    dots = np.concatenate(
        [
            np.einsum("tij,tj->ti", s.normals[s.triangles], s.face_normals).ravel()
            for s in body.segments
            if len(s.triangles)
        ]
    )
    assert (dots > 0).mean() > 0.95


def test_sites_are_located_from_the_files_translations(model):
    # dork: `DEF hanim_skull_tip Site { translation 0 0.12 0 }` inside
    # `hanim_skull_pos Transform { translation 0 1.74 0 }` under skullbase.
    (tip,) = model(FW + "dork-proto.wrl").sites
    assert tip.name == "skull_tip" and np.allclose(tip.position, [0, 1.86, 0])
    body = model(FW + "dork-proto.wrl").body
    assert body.joints[tip.joint].name == "skullbase"
    # BoxMan: <HAnimSite name='skull_tip' translation='-0.0029 1.7771 0.0274'> and four more;
    # the viewpoint holder site (containerField='viewpoints') is not part of the skeleton.
    boxman = model("x3d/BoxMan.x3d")
    sites = {s.name: s for s in boxman.sites}
    assert sorted(sites) == [
        "l_hand_tip",
        "l_middistal_tip",
        "r_hand_tip",
        "r_middistal_tip",
        "skull_tip",
    ]
    assert np.allclose(sites["l_hand_tip"].position, [0.1912, 0.6976, -0.0710])
    assert boxman.body.joints[sites["r_middistal_tip"].joint].name == "r_midtarsal"
