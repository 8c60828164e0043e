"""Every real model in ../shared/data parses, and what it holds is what the files say."""

from __future__ import annotations

import pytest

from snhc.content.vrml import parse_file

# Joints per model (H-Anim `Joint` PROTO instances, or X3D `HAnimJoint`), counted in the files.
JOINTS = {
    "vrml/nancy_3name3d_v1.2b.wrl": 17,
    "vrml/NancyPrototypes_xj3d.wrl": 17,
    "vrml/freewrl_hanim/nancy_h-anim.wrl": 17,
    "vrml/freewrl_hanim/dilbert_005.wrl": 79,
    "vrml/freewrl_hanim/SphereMan_1.1.wrl": 77,
    "vrml/freewrl_hanim/joe_1.1.wrl": 77,
    "vrml/freewrl_hanim/joe_ss_1.1.wrl": 77,
    "vrml/freewrl_hanim/nana_1.1.wrl": 77,
    "vrml/freewrl_hanim/nana_ss_1.1.wrl": 77,
    "vrml/freewrl_hanim/surprise.wrl": 47,
    "vrml/freewrl_hanim/dork-proto.wrl": 41,
    "vrml/freewrl_hanim/dork-extern.wrl": 41,
    "x3d/BoxMan.x3d": 17,
    "x3d/NancyNativeTags.x3d": 17,
}
GZIPPED = ["SphereMan_1.1.wrl", "dork-extern.wrl", "dork-proto.wrl", "joe_1.1.wrl",
           "joe_ss_1.1.wrl", "nana_1.1.wrl", "nana_ss_1.1.wrl", "surprise.wrl"]


def joints(scene):
    return [n for n in scene.walk() if n.type in ("Joint", "HAnimJoint")]


@pytest.mark.slow
def test_every_model_file_parses(shared_data):
    files = sorted(p for d in ("vrml", "x3d") for p in (shared_data / d).rglob("*")
                   if p.suffix in (".wrl", ".x3d"))
    assert len(files) == len(JOINTS) + len(GZIPPED)  # the decompressed/ copies too
    for path in files:
        scene = parse_file(path)
        rel = path.relative_to(shared_data).as_posix().replace("decompressed/", "")
        assert len(joints(scene)) == JOINTS[rel], rel
        # every warning is located: file, line and column of the node it is about
        assert all(d.file and d.line >= 1 and d.column >= 1 for d in scene.diagnostics), rel


@pytest.mark.parametrize("name", GZIPPED)
def test_gzipped_models_match_their_decompressed_copies(data_file, name):
    packed = parse_file(data_file(f"vrml/freewrl_hanim/{name}"))
    plain = parse_file(data_file(f"vrml/freewrl_hanim/decompressed/{name}"))
    a, b = joints(packed), joints(plain)
    assert [j.fields["name"] for j in a] == [j.fields["name"] for j in b]
    assert [j.fields["center"] for j in a] == [j.fields["center"] for j in b]
    assert [j.loc[1:] for j in a] == [j.loc[1:] for j in b]  # lines of the decompressed text


def test_nancy_vrml_joints_and_geometry(data_file):
    scene = parse_file(data_file("vrml/nancy_3name3d_v1.2b.wrl"))
    assert scene.diagnostics == [] and set(scene.protos) == {"Joint", "Segment", "Humanoid"}
    humanoid = scene.roots[0]
    assert humanoid.type == "Humanoid" and humanoid.def_name == "Humanoid"
    assert humanoid.fields["name"] == "nancy" and humanoid.fields["version"] == "1.1"
    assert len(humanoid.fields["joints"]) == 17 and humanoid.loc[1:] == (88, 14)
    root = humanoid.fields["humanoidBody"][0]
    assert root.fields["name"] == "HumanoidRoot"
    assert root.fields["center"] == (-0.00405, 0.855, -0.000113)
    assert root.body[0].type == "Transform"
    assert root.body[0].fields["children"] is root.fields["children"]
    ifs = next(n for n in scene.walk() if n.type == "IndexedFaceSet")
    assert ifs.fields["coord"].fields["point"].shape == (91, 3)
    assert ifs.fields["coordIndex"][:8].tolist() == [0, 1, 40, -1, 1, 2, 40, -1]
    assert len(scene.routes) == 144


def test_x3d_nancy_has_the_same_skeleton_as_the_vrml_nancy(data_file):
    wrl = joints(parse_file(data_file("vrml/nancy_3name3d_v1.2b.wrl")))
    x3d = parse_file(data_file("x3d/NancyNativeTags.x3d"))
    xj = joints(x3d)
    assert [j.fields["center"] for j in xj] == [j.fields["center"] for j in wrl]
    assert xj[0].fields["name"] == "humanoid_root" and xj[1].fields["name"] == "sacroiliac"
    humanoid = x3d.roots[0]
    assert humanoid.type == "HAnimHumanoid" and humanoid.fields["skeleton"] == [xj[0]]
    assert humanoid.fields["joints"][0] is xj[0]  # USE: the very same node
    assert len(x3d.routes) == 162 and x3d.meta["creator"] == "Cindy Ballreich"


def test_x3d_boxman_skin_and_external_proto(data_file):
    scene = parse_file(data_file("x3d/BoxMan.x3d"))
    humanoid = next(n for n in scene.roots if n.type == "HAnimHumanoid")
    assert humanoid.fields["skinCoord"].fields["point"].shape == (224, 3)
    assert len(humanoid.fields["segments"]) == 17 and len(humanoid.fields["sites"]) == 5
    l_hip = next(j for j in joints(scene) if j.fields["name"] == "l_hip")
    assert l_hip.fields["skinCoordIndex"][:5].tolist() == [12, 13, 14, 15, 16]
    animator = scene.defs["ANIMATOR"]
    assert animator.type == "LOA1_WalkAnimation" and animator.body is None
    assert any("LOA1_WalkAnimation.wrl" in w and "not found" in w
               for w in map(str, scene.diagnostics))
    script = scene.defs["ENGINE"]
    assert script.fields["humanoid"] is humanoid and script.fields["rotation"] == (1, 0, 0, 0)


def test_dork_extern_refuses_the_network_but_keeps_the_interface(data_file):
    scene = parse_file(data_file("vrml/freewrl_hanim/dork-extern.wrl"))
    refused = [w for w in map(str, scene.diagnostics) if "refused network" in w]
    assert len(refused) == 5 and "dork-extern.wrl:3:1:" in refused[0]
    root = joints(scene)[0]
    assert root.body is None and root.fields["name"] == "hanim_HumanoidRoot"
    assert root.fields["center"] == (0.0, 0.65, 0.0)
