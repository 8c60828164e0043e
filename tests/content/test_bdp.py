"""The BDP file: exact round trips, bulk parsing, and errors located by line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from snhc.content.bdp import dumps, loads, read_bdp, write_bdp
from snhc.content.errors import ParseError, SnhcError
from snhc.content.model import Body, Joint, Material, Segment


def bits(a: np.ndarray) -> np.ndarray:
    """The raw bits of a float array (so -0.0 != 0.0 and every last ulp counts)."""
    a = np.ascontiguousarray(a)
    return a.view(np.uint32 if a.dtype == np.float32 else np.uint64)


def assert_same_body(a: Body, b: Body) -> None:
    assert (a.name, a.metres_per_unit, a.provenance) == (b.name, b.metres_per_unit, b.provenance)
    assert a.materials == b.materials
    assert [(j.name, j.parent, j.source_name) for j in a.joints] == [
        (j.name, j.parent, j.source_name) for j in b.joints
    ]
    for ja, jb in zip(a.joints, b.joints, strict=True):
        assert jb.center.dtype == np.float64
        assert np.array_equal(bits(ja.center), bits(jb.center))
    assert len(a.segments) == len(b.segments)
    for sa, sb in zip(a.segments, b.segments, strict=True):
        assert (sa.name, sa.joint, sa.material) == (sb.name, sb.joint, sb.material)
        for field, dtype in [("positions", np.float32), ("normals", np.float32),
                             ("face_normals", np.float32), ("skin_weights", np.float32)]:
            va, vb = getattr(sa, field), getattr(sb, field)
            if va is None:
                assert vb is None
                continue
            assert vb.dtype == dtype and vb.shape == va.shape
            assert np.array_equal(bits(va), bits(vb)), field
        assert sb.triangles.dtype == np.uint32 and np.array_equal(sa.triangles, sb.triangles)
        if sa.skin_joints is None:
            assert sb.skin_joints is None
        else:
            assert sb.skin_joints.dtype == np.uint16
            assert np.array_equal(sa.skin_joints, sb.skin_joints)


def awkward_floats(rng: np.random.Generator, n: int) -> np.ndarray:
    """float32 values that are hard to print exactly: random bit patterns, tiny, huge, -0."""
    raw = rng.integers(0, 2**32, n, dtype=np.uint64).astype(np.uint32).view(np.float32)
    raw = np.where(np.isfinite(raw), raw, np.float32(1.5))
    special = np.array([0.1, -0.0, 1e-45, 3.4028235e38, 1 / 3, 16777217.0], np.float32)
    raw[: len(special)] = special
    return raw


def sample_body() -> Body:
    rng = np.random.default_rng(7)
    joints = [
        Joint("HumanoidRoot", -1, np.array([0.0, 0.824, 0.0277])),
        Joint("sacroiliac", 0, np.array([0.1, 1 / 3, -2.5e-310]), source_name="hips"),
        Joint("l_hip", 1, np.array([0.095, 0.9171, 0.0029]), source_name='left "hip"'),
    ]
    materials = [
        Material("skin", (0.87, 0.67, 0.54), (0.1, 0.1, 0.1), (0.0, 0.0, 0.0), 0.3, 0.12, 0.0),
        Material("glass, blue", (0.2, 0.3, 0.9), transparency=0.5),
    ]
    rigid = Segment(
        "pelvis", 1, 0,
        awkward_floats(rng, 12).reshape(4, 3),
        rng.standard_normal((4, 3)).astype(np.float32),
        np.array([[0, 1, 2], [0, 2, 3]], np.uint32),
        rng.standard_normal((2, 3)).astype(np.float32),
    )
    w = rng.random((5, 4)).astype(np.float32)
    skinned = Segment(
        "skin mesh", 2, 1,
        rng.standard_normal((5, 3)).astype(np.float32),
        rng.standard_normal((5, 3)).astype(np.float32),
        np.array([[0, 1, 2], [2, 3, 4], [4, 3, 1]], np.uint32),
        rng.standard_normal((3, 3)).astype(np.float32),
        rng.integers(0, 3, (5, 4)).astype(np.uint16),
        w / w.sum(axis=1, keepdims=True),
    )
    empty = Segment("empty", 0, 0, np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32),
                    np.zeros((0, 3), np.uint32), np.zeros((0, 3), np.float32))
    provenance = {
        "source": "nancy_3name3d_v1.2b.wrl",
        "license": "Copyright (c) 1997 «3Name3D»\nAll rights reserved.\t\"quoted\" \\ back",
    }
    return Body("Nancy — test", joints, [rigid, skinned, empty], materials, 0.001, provenance)


def test_round_trip_is_bit_exact(tmp_path):
    body = sample_body()
    path = write_bdp(body, tmp_path / "body.bdp")
    back = read_bdp(path)
    assert_same_body(body, back)
    assert dumps(back) == path.read_text(encoding="utf-8")  # writing again changes nothing


def test_file_keeps_the_paper_structure():
    text = dumps(sample_body())
    lines = text.splitlines()
    assert lines[0] == "BDP 1.0"
    assert "segments 3" in lines
    head = next(ln for ln in lines if ln.startswith('segment "pelvis"'))
    assert head == 'segment "pelvis" joint 1 material 0 vertices 4 triangles 2 skin 0'
    at = lines.index(head)
    assert lines[at + 1] == "positions" and lines[at + 6] == "normals"
    assert lines[at + 11 : at + 14] == ["triangles", "0 1 2", "0 2 3"]
    assert lines[-1] == "end"


def test_shortest_float32_text():
    seg = Segment("s", 0, 0, np.array([[0.1, -0.0, 1.5]], np.float32),
                  np.array([[0.0, 1.0, 0.0]], np.float32), np.zeros((0, 3), np.uint32),
                  np.zeros((0, 3), np.float32))
    body = Body("b", [Joint("HumanoidRoot", -1, np.zeros(3))], [seg], [Material()])
    lines = dumps(body).splitlines()
    assert lines[lines.index("positions") + 1] == "0.1 -0.0 1.5"


@settings(max_examples=40, deadline=None)
@given(hnp.arrays(np.float32, st.integers(1, 30).map(lambda n: (n, 3)),
                  elements=st.floats(width=32, allow_nan=False, allow_infinity=False)))
def test_any_float32_positions_round_trip(positions):
    n = len(positions)
    seg = Segment("s", 0, 0, positions, positions[::-1].copy(),
                  np.zeros((0, 3), np.uint32), np.zeros((0, 3), np.float32),
                  np.zeros((n, 4), np.uint16), np.abs(np.hstack([positions, positions[:, :1]])))
    body = Body("b", [Joint("HumanoidRoot", -1, positions[0].astype(np.float64))], [seg],
                [Material()])
    assert_same_body(body, loads(dumps(body)))


def test_writer_refuses_inconsistent_arrays():
    body = sample_body()
    body.segments[0].normals = body.segments[0].normals[:3]
    with pytest.raises(ValueError, match=r"'pelvis': normals has shape \(3, 3\), expected \(4, 3"):
        dumps(body)
    body = sample_body()
    body.segments[1].skin_weights = None  # joints without weights
    with pytest.raises(ValueError, match="skin_weights"):
        dumps(body)


def test_writer_refuses_values_that_are_not_finite():
    body = sample_body()
    body.segments[0].positions = body.segments[0].positions.copy()
    body.segments[0].positions[1, 2] = np.nan
    with pytest.raises(ValueError, match="'pelvis': positions holds a value that is not finite"):
        dumps(body)


@pytest.mark.parametrize("bad", ["nan", "inf", "-1e39"])  # -1e39 overflows a float32
def test_error_number_that_is_not_finite_names_its_line(bad):
    text = dumps(sample_body())
    lines = text.splitlines()
    at = line_of(text, "normals") + 1
    lines[at - 1] = f"0.0 {bad} 0.0"
    err = parse_error("\n".join(lines))
    assert err.line == at and "normals: not a finite number" in err.message


@pytest.mark.parametrize("bad", ["nan", "-inf"])
def test_error_scalar_that_is_not_finite(bad):
    text = dumps(sample_body())
    lines = text.splitlines()
    at = line_of(text, '"HumanoidRoot"')
    lines[at - 1] = lines[at - 1].replace(" 0.0 ", f" {bad} ", 1)
    err = parse_error("\n".join(lines))
    assert err.line == at and "joint centre: not a finite number" in err.message


def test_comments_and_blank_lines_between_records():
    text = dumps(sample_body()).replace("materials 2\n", "# the materials\n\nmaterials 2\n")
    text = text.replace("\nend\n", "\n  \n# done\nend\n# trailing comment\n")
    assert_same_body(sample_body(), loads(text))


def test_byte_order_mark_and_crlf_are_tolerated(tmp_path):
    path = tmp_path / "windows.bdp"
    path.write_bytes(b"\xef\xbb\xbf" + dumps(sample_body()).replace("\n", "\r\n").encode())
    assert_same_body(sample_body(), read_bdp(path))


def line_of(text: str, needle: str, nth: int = 0) -> int:
    """1-based number of the `nth` line that starts with `needle`."""
    hits = [i + 1 for i, ln in enumerate(text.splitlines()) if ln.startswith(needle)]
    return hits[nth]


def parse_error(text: str) -> ParseError:
    with pytest.raises(ParseError) as info:
        loads(text, "bad.bdp")
    assert info.value.file == "bad.bdp"
    return info.value


def test_error_not_a_bdp_file():
    err = parse_error("#VRML V2.0 utf8\nTransform {}\n")
    assert err.line == 1 and "not a BDP file" in err.message


def test_error_unsupported_version():
    err = parse_error(dumps(sample_body()).replace("BDP 1.0", "BDP 2.0", 1))
    assert err.line == 1 and "version 2.0" in err.message


def test_error_bad_number_in_a_block_names_its_line():
    text = dumps(sample_body())
    lines = text.splitlines()
    at = line_of(text, "positions") + 2  # third vertex of the first segment
    lines[at - 1] = "0.5 zero 0.25"
    err = parse_error("\n".join(lines))
    assert err.line == at and "positions" in err.message and "zero" in err.message


def test_error_short_row_names_its_line():
    text = dumps(sample_body())
    lines = text.splitlines()
    at = line_of(text, "face_normals", 1) + 1
    lines[at - 1] = "1.0 2.0"
    err = parse_error("\n".join(lines))
    assert err.line == at and "face_normals" in err.message


def test_error_fractional_triangle_index():
    text = dumps(sample_body()).replace("\n0 2 3\n", "\n0 2.5 3\n", 1)
    err = parse_error(text)
    assert err.line == line_of(text, "0 2.5 3") and "integers" in err.message


def test_error_triangle_index_out_of_range():
    text = dumps(sample_body()).replace("\n0 2 3\n", "\n0 2 4\n", 1)
    err = parse_error(text)
    assert err.line == line_of(text, "0 2 4") and "out of range [0, 4)" in err.message


def test_error_skin_joint_out_of_range():
    body = sample_body()
    body.segments[1].skin_joints[3, 2] = 9
    text = dumps(body)
    err = parse_error(text)
    assert err.line == line_of(text, "skin_joints") + 4 and "skin joint" in err.message


def test_error_truncated_file():
    text = dumps(sample_body())
    cut = "\n".join(text.splitlines()[: line_of(text, "normals", 1) + 2])
    err = parse_error(cut)
    assert err.line == len(cut.splitlines()) and "ends inside the normals block" in err.message


def test_error_bad_parent_and_segment_joint():
    text = dumps(sample_body()).replace('"l_hip" 1 ', '"l_hip" 7 ')
    err = parse_error(text)
    assert err.line == line_of(text, '"l_hip"') and "parent 7" in err.message
    text = dumps(sample_body()).replace('segment "pelvis" joint 1', 'segment "pelvis" joint 3')
    err = parse_error(text)
    assert err.line == line_of(text, 'segment "pelvis"') and "segment joint 3" in err.message


@pytest.mark.parametrize("parents", [(-1, 2, 1), (-1, 1, 1), (-1, 0, 2), (0, -1, 1)])
def test_error_forward_or_cyclic_parent(parents):
    """A parent comes before its child (docs/bdp-format.md): a forward link, a joint its own
    parent, or a loop (1 -> 2 -> 1) is refused at the first joint that breaks the rule."""
    body = sample_body()
    for joint, parent in zip(body.joints, parents, strict=True):
        joint.parent = parent
    text = dumps(body)
    bad = next(i for i, p in enumerate(parents) if p >= i)
    err = parse_error(text)
    assert "not a joint before it" in err.message
    assert err.line == line_of(text, f'"{body.joints[bad].name}"')


def test_error_rows_split_across_lines():
    """2 + 4 numbers over two rows hold the right total: still a damaged block."""
    text = dumps(sample_body())
    line = line_of(text, "positions") + 1
    rows = text.split("\n")
    first = rows[line - 1].split(" ")
    rows[line - 1 : line + 1] = [" ".join(first[:2]), first[2] + " " + rows[line]]
    err = parse_error("\n".join(rows))
    assert err.line == line and "expected 3 numbers" in err.message


def test_error_lone_surrogate_in_a_name():
    text = dumps(sample_body()).replace('name "Nancy', 'name "\\ud800Nancy')
    err = parse_error(text)
    assert err.line == 2 and "lone surrogate" in err.message


def test_error_a_record_line_of_megabytes():
    text = dumps(sample_body()).replace('"skin" 0.87', '"skin" ' + "12 " * 400_000 + "0.87")
    err = parse_error(text)
    assert err.line == line_of(text, '"skin"') and "line longer than" in err.message


def test_blank_lines_between_records_are_skipped_in_bulk():
    text = dumps(sample_body()).replace("\nmaterials", "\n" + "\n" * 200_000 + "materials")
    body = loads(text)
    assert len(body.materials) == 2


def test_unreadable_file_is_one_line(tmp_path, monkeypatch):
    path = tmp_path / "b.bdp"
    path.write_text(dumps(sample_body()))

    def refuse(self):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(Path, "read_bytes", refuse)
    with pytest.raises(SnhcError, match="b.bdp: cannot read: Permission denied"):
        read_bdp(path)


def test_error_text_after_end_and_bad_string():
    err = parse_error(dumps(sample_body()) + "\nextra\n")
    assert "after 'end'" in err.message
    text = dumps(sample_body()).replace('name "Nancy — test"', "name Nancy")
    err = parse_error(text)
    assert err.line == 2 and "quoted string" in err.message


def test_error_not_utf8(tmp_path):
    path = tmp_path / "x.bdp"
    path.write_bytes(b"BDP 1.0\nname \"\xff\"\n")
    with pytest.raises(ParseError) as info:
        read_bdp(path)
    assert "UTF-8" in info.value.message


def test_worked_example_in_the_docs_reads():
    doc = Path(__file__).resolve().parents[2] / "docs" / "bdp-format.md"
    example = doc.read_text(encoding="utf-8").split("```\nBDP 1.0\n", 1)[1].split("```", 1)[0]
    text = "BDP 1.0\n" + example
    body = loads(text, str(doc))
    assert dumps(body) == text  # the example is exactly what the writer produces
    assert [j.name for j in body.joints] == ["HumanoidRoot", "sacroiliac"]
    assert body.joints[1].source_name == "hips"
    assert body.provenance["license"] == "CC0 1.0\nNo rights reserved."
    belt = body.segments[1]
    assert belt.skin_joints[0].tolist() == [0, 1, 0, 0]
    assert belt.skin_weights[0].tolist() == [0.25, 0.75, 0.0, 0.0]
    pelvis = body.segments[0]
    centre = pelvis.positions.mean(axis=0)
    outward = np.einsum("ij,ij->i", pelvis.face_normals,
                        pelvis.positions[pelvis.triangles].mean(axis=1) - centre)
    assert (outward > 0).all()
