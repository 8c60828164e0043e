"""Bad input: errors name file, line and column; warnings never raise; limits stop abuse."""

from __future__ import annotations

import gzip

import pytest

from snhc.content.errors import ParseError
from snhc.content.vrml import parse_file, parse_string

HEAD = "#VRML V2.0 utf8\n"


def error_of(text: str, **kw) -> ParseError:
    with pytest.raises(ParseError) as err:
        parse_string(text, "t.wrl", **kw)
    assert err.value.file == "t.wrl"
    return err.value


@pytest.mark.parametrize("text, line, column, words", [
    ("Group {}", 1, 1, "#VRML V2.0 utf8"),
    ("#VRML V1.0 ascii\nSeparator {}", 1, 1, "VRML 1.0"),
    ("#VRML V2.0 latin1\n", 1, 12, "encoding"),
    (HEAD + 'WorldInfo { title "open', 2, 19, "unterminated string"),
    (HEAD + "Group { children [ Shape {} ", 2, 29, "end of file"),
    (HEAD + "Transform { translation 1 2 }", 2, 29, "a number"),
    (HEAD + "Material { diffuseColor 1 0 x }", 2, 29, "'x'"),
    (HEAD + "Shape { geometry [ Box {} ] }", 2, 18, "node or NULL"),
    (HEAD + "PROTO P [ field SFWhat x 1 ] { Group {} }", 2, 17, "field type"),
    (HEAD + "ROUTE a TO b.c", 2, 7, "node.event"),
    (HEAD + "Switch { whichChoice 1.5 }", 2, 22, "integer"),
    (HEAD + "} Group {}", 2, 1, "node type"),
    # Python's float() takes these; VRML numbers are decimals and must stay finite.
    (HEAD + "Transform { translation nan 0 0 }", 2, 25, "expected a number, found 'nan'"),
    (HEAD + "Transform { scale 1 inf 1 }", 2, 21, "found 'inf'"),
    (HEAD + "Transform { translation 1e999 0 0 }", 2, 25, "out of range: '1e999'"),
    (HEAD + "Coordinate { point [ 0 0 0, 1 -1e400 0 ] }", 2, 31, "out of range"),
    (HEAD + "Material { transparency Infinity }", 2, 25, "a number"),
])
def test_errors_name_line_and_column(text, line, column, words):
    err = error_of(text)
    assert (err.line, err.column) == (line, column), err
    assert words in err.message
    assert str(err).startswith(f"t.wrl:{line}:{column}: ")


def test_unknown_nodes_and_fields_warn_with_location_and_are_kept():
    scene = parse_string(HEAD + 'Transform {\n  bogus 1 2 3\n  children Gadget { size 4 5'
                         ' label "x" parts [ Box {} ] }\n}', "w.wrl")
    assert list(map(str, scene.diagnostics)) == [
        "w.wrl:3:3: unknown field 'bogus' in Transform (ignored)",
        "w.wrl:4:12: unknown node type 'Gadget': fields kept as parsed",
    ]
    gadget = scene.roots[0].fields["children"][0]
    assert gadget.fields["size"] == (4.0, 5.0) and gadget.fields["label"] == "x"
    assert gadget.fields["parts"][0].type == "Box"


def test_use_of_an_undefined_name_warns():
    scene = parse_string(HEAD + "Group { children [ USE nothing Shape {} ] }", "u.wrl")
    assert [n.type for n in scene.roots[0].fields["children"]] == ["Shape"]
    assert list(map(str, scene.diagnostics)) == [
        "u.wrl:2:24: USE of undefined name 'nothing' (ignored)"]


def nest(levels: int) -> str:
    return HEAD + "Group { children " * (levels - 1) + "Group {}" + " }" * (levels - 1)


def test_nesting_limit():
    err = error_of(nest(300))
    assert "max_depth" in err.message and err.line == 2
    assert error_of(nest(11), max_depth=10).column == 10 * 17 + 1
    assert len(parse_string(nest(10), max_depth=10).roots) == 1
    assert len(parse_string(nest(256)).roots) == 1  # the default limit is reachable


def test_exponential_proto_nesting_hits_the_node_limit():
    protos = ["PROTO P0 [] { Group {} }"]
    protos += [f"PROTO P{i} [] {{ Group {{ children [ P{i - 1} {{}} P{i - 1} {{}} ] }} }}"
               for i in range(1, 40)]
    err = error_of(HEAD + "\n".join(protos) + "\nP39 {}", max_nodes=10_000)
    assert "max_nodes" in err.message


def test_file_size_gzip_bomb_and_truncated_gzip(tmp_path):
    big = tmp_path / "big.wrl"
    big.write_text(HEAD + "Group {}" + " " * 5000)
    with pytest.raises(ParseError, match="max_bytes"):
        parse_file(big, max_bytes=1000)
    bomb = tmp_path / "bomb.wrl"
    bomb.write_bytes(gzip.compress((HEAD + " " * (8 << 20)).encode()))
    assert bomb.stat().st_size < 20_000
    with pytest.raises(ParseError, match="decompressed size"):
        parse_file(bomb, max_bytes=1 << 20)
    cut = tmp_path / "cut.wrl"
    cut.write_bytes(gzip.compress((HEAD + "Group {}" * 1000).encode())[:60])
    with pytest.raises(ParseError, match="truncated gzip") as err:
        parse_file(cut)
    assert err.value.file == str(cut) and err.value.line == 1


def test_latin1_text_is_read_with_a_warning(tmp_path):
    path = tmp_path / "old.wrl"
    path.write_bytes((HEAD + 'WorldInfo { title "caf\xe9" }').encode("latin-1"))
    scene = parse_file(path)
    assert scene.roots[0].fields["title"] == "caf\xe9"
    assert list(map(str, scene.diagnostics)) == [f"{path}:2:23: not valid UTF-8: read as Latin-1"]


X3D = "<X3D><Scene>{}</Scene></X3D>"


def test_x3d_errors_and_warnings_have_locations():
    with pytest.raises(ParseError) as err:
        parse_string(X3D.format("<Group>\n  <Shape></Group>"), "a.x3d")
    assert (err.value.file, err.value.line, err.value.column) == ("a.x3d", 2, 12)
    with pytest.raises(ParseError) as err:
        parse_string(X3D.format("\n<Transform translation='1 2 nope'/>"), "b.x3d")
    assert (err.value.line, err.value.column) == (2, 1) and "Transform.translation" in str(
        err.value)
    scene = parse_string(X3D.format("<Group>\n<Gizmo a='1'/><Shape USE='none'/></Group>"),
                         "c.x3d")
    assert list(map(str, scene.diagnostics)) == [
        "c.x3d:2:1: unknown node type 'Gizmo': attributes kept as strings",
        "c.x3d:2:15: USE of undefined name 'none' (ignored)"]
    assert [d.code for d in scene.diagnostics] == ["vrml/unknown-node", "vrml/undefined-use"]
    assert scene.roots[0].fields["children"][0].fields["a"] == "1"
    with pytest.raises(ParseError, match="root element is <svg>"):
        parse_string("<svg/>", "d.x3d")


@pytest.mark.parametrize("text", [
    HEAD + "Transform { translation 1" + " ,\n" * 100_000 + "x }",
    HEAD + "Transform { rotation 0 1 0" + " " * 100_000 + "# c\n" * 1000,
    HEAD + 'WorldInfo { title "' + "\\\\ a " * 100_000,
    HEAD + "Coordinate { point [" + " 1.5" * 100_000 + " 1e5e5 ] }",
    HEAD + "Group {" * 2 + "#" * 100_000,
])
def test_long_runs_fail_fast(text):
    with pytest.raises(ParseError):
        parse_string(text, "long.wrl")


def test_missing_brace_after_a_node_type():
    err = error_of(HEAD + "Group\n  Shape {}")
    assert (err.line, err.column) == (3, 3) and "expected '{' after Group" in err.message


def test_x3d_elements_named_like_reader_internals_are_just_unknown_nodes():
    scene = parse_string("<X3D><Scene><node/><field_/><_end/></Scene></X3D>", "n.x3d")
    assert [n.type for n in scene.roots] == ["node", "field_", "_end"]
    assert len(scene.diagnostics) == 3


def test_utf16_x3d_file(tmp_path):
    path = tmp_path / "u.x3d"
    path.write_bytes("<X3D><Scene><WorldInfo title='caf\u00e9'/></Scene></X3D>".encode("utf-16"))
    scene = parse_file(path)
    assert scene.roots[0].fields["title"] == "caf\u00e9" and scene.diagnostics == []
