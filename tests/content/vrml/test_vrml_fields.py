"""Field types, syntax details and defaults of the VRML97 classic encoding."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.content.errors import ParseError
from snhc.content.vrml import Image, parse_string

HEAD = "#VRML V2.0 utf8\n"


def script(fields: str):
    """A Script declaring fields, which allows every field type."""
    scene = parse_string(HEAD + "Script {\n" + fields + "\n}")
    assert scene.diagnostics == []
    return scene.roots[0].fields


def test_every_sf_type():
    f = script("""
        field SFBool b TRUE  field SFInt32 i -0x1F  field SFFloat x 2.5e-1
        field SFTime t 10  field SFVec2f v2 1 2  field SFVec3f v3 1,2,3
        field SFRotation r 0 1 0 1.57  field SFColor c 1 .5 0
        field SFString s "say \\"hi\\" \\\\ there"  field SFNode n NULL
        field SFImage img 2 1 3 0xFF0000 0x00FF00
    """)
    assert f["b"] is True and f["i"] == -31 and f["x"] == 0.25 and f["t"] == 10.0
    assert f["v2"] == (1.0, 2.0) and f["v3"] == (1.0, 2.0, 3.0)
    assert f["r"] == (0.0, 1.0, 0.0, 1.57) and f["c"] == (1.0, 0.5, 0.0)
    assert f["s"] == 'say "hi" \\ there' and f["n"] is None
    img = f["img"]
    assert isinstance(img, Image) and (img.width, img.height, img.components) == (2, 1, 3)
    assert img.pixels.tolist() == [0xFF0000, 0x00FF00]


def test_every_mf_type_with_commas_comments_and_single_values():
    f = script("""
        field MFBool bs [TRUE FALSE]  field MFInt32 is [1, 2, -3 # comment ] here
                                                         4 0x10]
        field MFFloat fs [ 1.5, 2 ]  field MFTime ts 7
        field MFVec2f v2 [0 1, 2 3]  field MFVec3f v3 [1 2 3 4 5 6,]
        field MFRotation rs [0 0 1 0]  field MFColor cs 1 0 0
        field MFString ss ["a" "b, c"]  field MFString one "solo"
        field MFNode ns [Group {} Transform {}]  field MFVec3f empty []
    """)
    assert f["bs"] == [True, False]
    assert f["is"].dtype == np.int64 and f["is"].tolist() == [1, 2, -3, 4, 16]
    assert f["fs"].tolist() == [1.5, 2.0] and f["ts"].tolist() == [7.0]
    assert f["v2"].shape == (2, 2) and f["v3"].tolist() == [[1, 2, 3], [4, 5, 6]]
    assert f["rs"].shape == (1, 4) and f["cs"].tolist() == [[1.0, 0.0, 0.0]]
    assert f["ss"] == ["a", "b, c"] and f["one"] == ["solo"]
    assert [n.type for n in f["ns"]] == ["Group", "Transform"]
    assert f["empty"].shape == (0, 3) and f["v3"].dtype == np.float64


def test_defaults_are_filled_in():
    scene = parse_string(HEAD + "Transform { translation 1 2 3 } Material {} "
                                "IndexedFaceSet {} Viewpoint {} Switch {} LOD {}")
    t, m, ifs, vp, sw, lod = scene.roots
    assert t.fields["translation"] == (1.0, 2.0, 3.0)
    assert t.fields["rotation"] == (0.0, 0.0, 1.0, 0.0) and t.fields["scale"] == (1, 1, 1)
    assert t.fields["children"] == [] and t.fields["bboxSize"] == (-1.0, -1.0, -1.0)
    assert m.fields["diffuseColor"] == (0.8, 0.8, 0.8) and m.fields["shininess"] == 0.2
    assert ifs.fields["coord"] is None and ifs.fields["ccw"] is True
    assert ifs.fields["coordIndex"].shape == (0,) and ifs.fields["creaseAngle"] == 0.0
    assert vp.fields["position"] == (0.0, 0.0, 10.0)
    assert vp.fields["fieldOfView"] == pytest.approx(0.785398)
    assert sw.fields["whichChoice"] == -1 and lod.fields["range"].size == 0


def test_default_lists_are_not_shared_and_arrays_are_read_only():
    a, b = parse_string(HEAD + "Group {} Group {}").roots
    a.fields["children"].append("x")
    assert b.fields["children"] == []
    ext = parse_string(HEAD + "Extrusion {}").roots[0]
    assert ext.fields["spine"].tolist() == [[0, 0, 0], [0, 1, 0]]
    with pytest.raises(ValueError):
        ext.fields["spine"][0, 0] = 5.0


def test_def_use_yields_the_same_node():
    scene = parse_string(HEAD + """
        DEF M Material { diffuseColor 1 0 0 }
        Shape { appearance Appearance { material USE M } }""")
    mat, shape = scene.roots
    assert shape.fields["appearance"].fields["material"] is mat
    assert mat.def_name == "M" and scene.defs["M"] is mat


def test_routes_are_kept_with_location():
    scene = parse_string(HEAD + "DEF T TimeSensor {}\nDEF I OrientationInterpolator {}\n"
                                "ROUTE T.fraction_changed TO I.set_fraction\n")
    (route,) = scene.routes
    assert (route.from_node, route.from_field, route.to_node, route.to_field) == (
        "T", "fraction_changed", "I", "set_fraction")
    assert route.loc == ("<string>", 4, 1)


def test_node_loc_is_line_and_column_of_the_type_name():
    scene = parse_string(HEAD + "\n  Group {\n children [\n    DEF X Shape {} ] }", "m.wrl")
    group = scene.roots[0]
    assert group.loc == ("m.wrl", 3, 3)
    assert group.fields["children"][0].loc == ("m.wrl", 5, 11)


def test_script_is_kept_not_run():
    scene = parse_string(HEAD + """DEF S Script {
        url "javascript: function f(v) { x = v; }"
        eventIn SFFloat set_v  eventOut SFFloat v_changed  field SFNode me USE S
    }""")
    s = scene.roots[0]
    assert s.fields["url"][0].startswith("javascript:")
    assert s.fields["me"] is s and "set_v" not in s.fields


def test_bad_numbers_give_parse_error_at_the_token():
    with pytest.raises(ParseError) as err:
        parse_string(HEAD + "Coordinate { point [ 1 2 3,\n 4 five 6 ] }", "bad.wrl")
    e = err.value
    assert (e.file, e.line, e.column) == ("bad.wrl", 3, 4) and "five" in e.message


def test_incomplete_vector_list_warns_and_drops_the_rest():
    scene = parse_string(HEAD + "Coordinate { point [ 1 2 3 4 ] }", "w.wrl")
    assert scene.roots[0].fields["point"].shape == (1, 3)
    assert len(scene.diagnostics) == 1 and str(scene.diagnostics[0]).startswith("w.wrl:2:")
