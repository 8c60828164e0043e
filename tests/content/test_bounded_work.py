"""Hostile models (issue 9): cycles and exponential expansions end in one located line.

Each file is generated here; `snhc convert` runs on it in a subprocess under a 1.5 GB address
space limit and a 120 s timeout (against a hang, not a time budget), and must print one error
line naming file:line:column and the limit, write nothing, and exit 1. A large ordinary model
(convex hexagons) must convert.
"""

from __future__ import annotations

import gzip
import json
import math
import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from snhc.content.errors import ParseError
from snhc.content.vrml import parse_string

MEMORY = 1536 << 20
HEAD = """#VRML V2.0 utf8
PROTO Joint [ exposedField SFString name "" exposedField SFVec3f center 0 0 0
  exposedField MFNode children [] ] { Transform { center IS center children IS children } }
PROTO Segment [ exposedField SFString name "" exposedField MFNode children [] ]
  { Group { children IS children } }
"""
ROOT = 'Joint { name "HumanoidRoot" children Segment { children %s } }\n'


def _limit_memory() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def convert(path: Path, out: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    """`snhc convert path -o out` under the memory limit and the timeout."""
    return subprocess.run(
        [sys.executable, "-m", "snhc.tools.cli", "convert", str(path), "-o", str(out)],
        capture_output=True, text=True, timeout=timeout, preexec_fn=_limit_memory,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
    )


def convert_fails(path: Path, tmp_path: Path) -> str:
    """`snhc convert path`: its one stderr line, after checking it failed and wrote nothing."""
    out = tmp_path / "pack"
    proc = convert(path, out)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 1 and len(lines) == 1, proc.stderr[-2000:]
    assert not out.exists()
    return lines[0]


def test_a_transform_used_inside_itself(tmp_path):
    path = tmp_path / "cycle.wrl"
    path.write_text(HEAD + ROOT % "DEF T Transform { children [ Shape { geometry Box {} }\n"
                    "  USE T ] }")
    line = convert_fails(path, tmp_path)
    assert f"{path}:7:7: USE T inside the Transform it names (DEF at line 6): a cycle" in line


def test_a_joint_used_inside_itself_is_a_cycle_not_a_missing_humanoid(tmp_path):
    path = tmp_path / "joint.wrl"
    path.write_text(HEAD + 'DEF J Joint { name "HumanoidRoot" children [\n  USE J ] }\n')
    line = convert_fails(path, tmp_path)
    assert f"{path}:7:7: USE J inside the Joint it names" in line
    assert "no H-Anim humanoid" not in line


def test_an_x3d_group_used_inside_itself(tmp_path):
    path = tmp_path / "cycle.x3d"
    path.write_text("<X3D><Scene><HAnimHumanoid><HAnimJoint containerField='skeleton' "
                    "name='HumanoidRoot'>\n<HAnimSegment>\n<Group DEF='G'><Shape><Box/></Shape>\n"
                    "  <Group USE='G'/></Group></HAnimSegment></HAnimJoint></HAnimHumanoid>"
                    "</Scene></X3D>\n")
    line = convert_fails(path, tmp_path)
    assert f"{path}:4:3: USE G inside the Group it names (DEF at line 3): a cycle" in line


def test_a_script_may_still_name_itself_and_its_parent():
    scene = parse_string("#VRML V2.0 utf8\nDEF G Group { children DEF S Script {\n"
                         "  field SFNode me USE S field SFNode group USE G } }", "s.wrl")
    script = scene.defs["S"]
    assert script.fields["me"] is script and script.fields["group"] is scene.defs["G"]
    x3d = parse_string("<X3D><Scene><Script DEF='S'><field name='me' type='SFNode' "
                       "accessType='initializeOnly'><Script USE='S'/></field></Script>"
                       "</Scene></X3D>", "s.x3d")
    assert x3d.defs["S"].fields["me"] is x3d.defs["S"]


def _grid_shape(n: int) -> str:
    """A Shape of an n x n grid of points in quads."""
    points = ", ".join(f"{i % n} {i // n} 0" for i in range(n * n))
    quads = " ".join(f"{r * n + c} {r * n + c + 1} {(r + 1) * n + c + 1} {(r + 1) * n + c} -1"
                     for r in range(n - 1) for c in range(n - 1))
    return (f"Shape {{ geometry IndexedFaceSet {{ coord Coordinate {{ point [ {points} ] }} "
            f"coordIndex [ {quads} ] }} }}")


@pytest.mark.slow
def test_def_use_doubling_stops_before_copying(tmp_path):
    # 13 levels of DEF Gi Group { children [USE Gi-1 USE Gi-1] } over a 2,500-vertex shape:
    # 8,192 copies, 20 million vertices (it used to exhaust 8 GB).
    defs = " ".join(f"DEF G{i} Group {{ children [ USE G{i - 1} USE G{i - 1} ] }}"
                    for i in range(1, 14))
    path = tmp_path / "doubling.wrl"
    path.write_text(HEAD + f"Switch {{ choice [\nDEF G0 {_grid_shape(50)}\n{defs} ] }}\n"
                    + ROOT % "USE G13")
    assert path.stat().st_size < 75_000
    line = convert_fails(path, tmp_path)
    assert f"{path}:7:8: the humanoid's shapes, every USE copy counted, come to more than" in line
    assert "(MAX_OUTPUT_BYTES)" in line


def test_a_long_use_chain_stops_at_the_walk_depth():
    chain = " ".join(f"DEF G{i} Group {{ children USE G{i - 1} }}" for i in range(1, 400))
    text = HEAD + f"Switch {{ choice [ DEF G0 Group {{}} {chain} ] }}\n" + ROOT % "USE G399"
    with pytest.raises(ParseError, match=r"deeper than 256 through USE \(MAX_DEPTH\)") as err:
        from snhc.content.hanim import extract

        extract(parse_string(text, "chain.wrl"))
    assert err.value.line == 6


def _spiral(corners: int) -> list[tuple[float, float]]:
    """A thin spiral band: out along one arm, back along the other (very concave)."""
    arm = [(i * 0.35, 1 + i * 0.08) for i in range(corners // 2)]
    out = [(r * math.cos(a), r * math.sin(a)) for a, r in arm]
    back = [((r + 0.04) * math.cos(a), (r + 0.04) * math.sin(a)) for a, r in arm]
    return out + back[::-1]


@pytest.mark.slow
def test_many_large_concave_faces_are_refused_before_triangulating(tmp_path):
    # 5,000 copies of a 256-corner spiral face (25 KB gzipped): it used to take 313 s.
    points = ", ".join(f"{x:.4f} {y:.4f} 0" for x, y in _spiral(256))
    face = " ".join(map(str, range(256))) + " -1\n"
    shape = (f"Shape {{ geometry IndexedFaceSet {{\n coord Coordinate {{ point [ {points} ] }} "
             f"coordIndex [ {face * 5000} ] }} }}")
    path = tmp_path / "spirals.wrl.gz"
    path.write_bytes(gzip.compress((HEAD + ROOT % shape).encode()))
    assert path.stat().st_size < 75_000
    line = convert_fails(path, tmp_path)
    assert f"{path}:6:74: IndexedFaceSet: triangulating the polygons takes 376,440,000" in line
    assert "(MAX_EAR_CLIP_WORK)" in line


@pytest.mark.slow
def test_large_faces_spread_over_many_shapes_share_the_files_budget(tmp_path):
    # The same spiral in 60 separate IndexedFaceSets: the 27th passes the file's budget.
    points = ", ".join(f"{x:.4f} {y:.4f} 0" for x, y in _spiral(256))
    face = " ".join(map(str, range(256)))
    shape = (f"Shape {{ geometry IndexedFaceSet {{ coord Coordinate {{ point [ {points} ] }} "
             f"coordIndex [ {face} ] }} }}\n")
    path = tmp_path / "shapes.wrl.gz"
    path.write_bytes(gzip.compress((HEAD + ROOT % f"[\n{shape * 60}]").encode()))
    assert path.stat().st_size < 75_000
    line = convert_fails(path, tmp_path)
    assert f"{path}:33:18: IndexedFaceSet: triangulating the polygons takes 2,032,776" in line


def _hexagons(rows: int, per_row: int) -> str:
    """A Shape of rows x per_row convex hexagons tiling a plane (a grid of points, every other
    one moved up or down a quarter)."""
    w = 2 * per_row + 2
    points = ", ".join(f"{c} {r + (-0.25 if (c + r) % 2 else 0.25)} 0"
                       for r in range(rows + 1) for c in range(w))
    faces = " ".join(" ".join(str(r * w + c + k) for k in (0, 1, 2, w + 2, w + 1, w)) + " -1"
                     for r in range(rows) for c in range(r % 2, 2 * per_row, 2))
    return (f"Shape {{ geometry IndexedFaceSet {{ coord Coordinate {{ point [ {points} ] }} "
            f"coordIndex [ {faces} ] }} }}")


@pytest.mark.slow
def test_many_convex_hexagons_convert_without_ear_clipping(tmp_path):
    # 50,000 hexagons (3 MB): ear-clipped one by one they needed 26,900,000 units (44 s), past
    # the budget; convex polygons are fanned in bulk and charged nothing (the whole conversion
    # takes about 4 s: the timeout only guards against a hang).
    path = tmp_path / "hexagons.wrl"
    path.write_text(HEAD + ROOT % _hexagons(200, 250))
    proc = convert(path, tmp_path / "pack")
    assert proc.returncode == 0, proc.stderr[-2000:]
    manifest = json.loads((tmp_path / "pack" / "manifest.json").read_text())
    assert manifest["triangles"] == 200_000
    assert manifest["vertices"] == 201 * 502 - 2  # every grid point but two corners


def test_proto_doubling_stops_at_the_first_instance(tmp_path):
    # P_i holds two P_(i-1): an instance of P39 is 2**40 nodes (it used to run 25-32 s).
    protos = "\n".join(["PROTO P0 [] { Group {} }"] + [
        f"PROTO P{i} [] {{ Group {{ children [ P{i - 1} {{}} P{i - 1} {{}} ] }} }}"
        for i in range(1, 40)])
    path = tmp_path / "protos.wrl"
    path.write_text(HEAD + protos + "\n" + ROOT % "P39 {}")
    assert path.stat().st_size < 3_000
    line = convert_fails(path, tmp_path)
    assert f"{path}:46:57: an instance of PROTO P39 makes 2,199,023,255,549 nodes" in line
    assert "(max_nodes)" in line


@pytest.mark.slow
def test_proto_defaults_doubling_stops_at_the_copy_limit(tmp_path):
    # P_i's interface default holds two P_(i-1): each level copies twice the last one's
    # nodes, under the file's node limit for 20 levels (it ran 56 s and 690 MB).
    protos = "\n".join(["PROTO P0 [ field MFNode k [] ] { Group { children IS k } }"] + [
        f"PROTO P{i} [ field MFNode k [ P{i - 1} {{}} P{i - 1} {{}} ] ] "
        "{ Group { children IS k } }" for i in range(1, 40)])
    path = tmp_path / "defaults.wrl"
    path.write_text(HEAD + protos + "\n" + ROOT % "P39 {}")
    line = convert_fails(path, tmp_path)
    assert f"{path}:19:30: a copy of a field default makes 16,382 nodes" in line
    assert "more than 100,000 nodes (MAX_COPIES)" in line


def test_x3d_proto_doubling_stops_at_the_first_instance(tmp_path):
    decls = ["<ProtoDeclare name='P0'><ProtoBody><Group/></ProtoBody></ProtoDeclare>"] + [
        f"<ProtoDeclare name='P{i}'><ProtoBody><Group><ProtoInstance name='P{i - 1}'/>"
        f"<ProtoInstance name='P{i - 1}'/></Group></ProtoBody></ProtoDeclare>"
        for i in range(1, 40)]
    path = tmp_path / "protos.x3d"
    path.write_text("<X3D><Scene>\n" + "\n".join(decls) + "\n<HAnimHumanoid><HAnimJoint "
                    "containerField='skeleton' name='HumanoidRoot'><ProtoInstance name='P39'/>"
                    "</HAnimJoint></HAnimHumanoid></Scene></X3D>\n")
    line = convert_fails(path, tmp_path)
    assert f"{path}:42:74: an instance of PROTO P39 makes 2,199,023,255,549 nodes" in line


@pytest.mark.slow
def test_a_long_chain_of_protos_is_located_at_its_instance():
    protos = ["PROTO P0 [] { Group {} }"] + [
        f"PROTO P{i} [] {{ Group {{ children P{i - 1} {{}} }} }}" for i in range(1, 3000)]
    text = "#VRML V2.0 utf8\n" + "\n".join(protos) + "\nGroup { children P2999 {} }\n"
    with pytest.raises(ParseError, match="PROTO P2999 nests PROTO instances too deep") as err:
        parse_string(text, "chain.wrl")
    assert (err.value.line, err.value.column) == (3002, 18)
    assert parse_string(text.replace("P2999 {}", "P200 {}"), "chain.wrl").roots
