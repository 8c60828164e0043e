"""PROTO / EXTERNPROTO: interface defaults, IS mapping, nesting, and local-only URLs."""

from __future__ import annotations

import pytest

from snhc.content.errors import ParseError, SnhcError
from snhc.content.vrml import parse_file, parse_string

HEAD = "#VRML V2.0 utf8\n"

JOINT = """
PROTO Joint [
  exposedField SFString name ""
  exposedField SFVec3f center 0 0 0
  exposedField MFNode children []
  exposedField SFRotation rotation 0 0 1 0
  eventIn MFNode addChildren
]
{ Transform { center IS center  children IS children  rotation IS rotation
              addChildren IS addChildren } }
"""


def test_instance_fields_hold_interface_values_and_body_is_resolved():
    scene = parse_string(HEAD + JOINT + """
        DEF root Joint { name "HumanoidRoot" center 0 0.9 0
          children [ Joint { name "sacroiliac" } ] }""")
    assert scene.diagnostics == []
    root = scene.roots[0]
    assert root.type == "Joint" and root.def_name == "root"
    assert root.fields["name"] == "HumanoidRoot" and root.fields["center"] == (0, 0.9, 0)
    assert root.fields["rotation"] == (0.0, 0.0, 1.0, 0.0)  # interface default
    (body,) = root.body
    assert body.type == "Transform" and body.fields["center"] == (0.0, 0.9, 0.0)
    assert body.fields["children"] is root.fields["children"]  # IS: the very same list
    assert body.fields["scale"] == (1.0, 1.0, 1.0)  # not mapped: Transform default
    child = root.fields["children"][0]
    assert child.fields["name"] == "sacroiliac" and child.body[0].type == "Transform"
    assert child.proto is root.proto and scene.protos["Joint"] is root.proto


def test_each_instance_gets_its_own_body():
    scene = parse_string(HEAD + JOINT + 'Joint { center 1 0 0 } Joint { center 2 0 0 }')
    a, b = scene.roots
    assert a.body[0] is not b.body[0]
    assert (a.body[0].fields["center"], b.body[0].fields["center"]) == ((1, 0, 0), (2, 0, 0))


def test_nested_protos_and_def_use_inside_a_body():
    scene = parse_string(HEAD + JOINT + """
        PROTO Limb [ field SFString n "limb"  field SFFloat r 1 ] {
          Group { children [
            Joint { name IS n  children [ DEF ball Shape { geometry Sphere { radius IS r } } ] }
            Transform { children USE ball } ] } }
        Limb { r 3 }  Limb {}""")
    assert scene.diagnostics == []
    big, small = scene.roots
    group = big.body[0]
    joint, transform = group.fields["children"]
    assert joint.type == "Joint" and joint.fields["name"] == "limb"
    ball = joint.fields["children"][0]
    assert transform.fields["children"][0] is ball  # DEF/USE sharing kept per instance
    assert ball.fields["geometry"].fields["radius"] == 3.0
    assert joint.body[0].fields["children"][0] is ball  # the nested instance was built too
    small_ball = small.body[0].fields["children"][0].fields["children"][0]
    assert small_ball is not ball and small_ball.fields["geometry"].fields["radius"] == 1.0


def test_a_proto_cannot_instantiate_itself():
    scene = parse_string(HEAD + "PROTO Loop [] { Loop {} }  Loop {}")
    assert any("unknown node type 'Loop'" in w for w in map(str, scene.diagnostics))
    assert scene.roots[0].body[0].type == "Loop" and scene.roots[0].body[0].body is None


def test_is_outside_a_proto_is_an_error_with_location():
    with pytest.raises(ParseError) as err:
        parse_string(HEAD + "Transform { center IS c }", "x.wrl")
    assert (err.value.line, err.value.column) == (2, 23)


def test_externproto_resolves_a_local_file_and_takes_its_defaults(tmp_path):
    (tmp_path / "protos").mkdir()
    (tmp_path / "protos" / "hanim.wrl").write_text(HEAD + JOINT.replace(
        'name ""', 'name "unnamed"'))
    model = tmp_path / "model.wrl"
    model.write_text(HEAD + """
        EXTERNPROTO Joint [ exposedField SFString name  exposedField MFNode children ]
          [ "http://example.com/hanim.wrl#Joint" "protos/hanim.wrl#Joint" ]
        Joint { children [ Joint { name "l_knee" } ] }""")
    scene = parse_file(model)
    root = scene.roots[0]
    assert root.fields["name"] == "unnamed"  # default from the external PROTO
    assert root.fields["center"] == (0.0, 0.0, 0.0)  # a field the EXTERNPROTO left out
    assert root.body[0].type == "Transform"
    assert root.fields["children"][0].fields["name"] == "l_knee"
    assert any("refused network" in w and "example.com" in w for w in map(str, scene.diagnostics))
    assert scene.protos["Joint"].source.endswith("hanim.wrl#Joint")


def test_urls_leaving_the_model_folder_are_refused(tmp_path):
    inner = tmp_path / "inner"
    inner.mkdir()
    (tmp_path / "secret.wrl").write_text(HEAD + "Group {}")
    (inner / "part.wrl").write_text(HEAD + "DEF P Shape {}")
    model = inner / "model.wrl"
    model.write_text(HEAD + 'Inline { url "../secret.wrl" }\nInline { url "part.wrl" }\n'
                     'Inline { url "/etc/passwd" }\nInline { url "file:///etc/hosts" }')
    scene = parse_file(model)
    outside, part, absolute, file_url = scene.roots
    assert outside.body is None and absolute.body is None and file_url.body is None
    assert part.body[0].type == "Shape" and part.body[0].def_name == "P"
    assert sum("leaves the model folder" in w for w in map(str, scene.diagnostics)) == 2
    assert any("refused network or non-local URL 'file:" in w for w in map(str, scene.diagnostics))
    assert [n.type for n in scene.walk()] == ["Inline", "Inline", "Shape", "Inline", "Inline"]


def test_inline_cycles_stop_with_a_warning(tmp_path):
    (tmp_path / "a.wrl").write_text(HEAD + 'Inline { url "b.wrl" }')
    (tmp_path / "b.wrl").write_text(HEAD + 'Inline { url "a.wrl" }')
    scene = parse_file(tmp_path / "a.wrl")
    inner = scene.roots[0].body[0]
    assert inner.type == "Inline" and inner.body is None
    assert any("cycle" in w for w in map(str, scene.diagnostics))


def test_a_symbolic_link_out_of_the_model_folder_is_refused(tmp_path):
    (tmp_path / "outside.wrl").write_text(HEAD + "Group {}")
    model_dir = tmp_path / "model"
    model_dir.mkdir()
    (model_dir / "link.wrl").symlink_to(tmp_path / "outside.wrl")
    (model_dir / "m.wrl").write_text(HEAD + 'Inline { url "link.wrl" }')
    scene = parse_file(model_dir / "m.wrl")
    assert scene.roots[0].body is None
    assert any("leaves the model folder" in w for w in map(str, scene.diagnostics))


def test_event_is_mappings_do_not_become_fields():
    scene = parse_string(HEAD + """PROTO J [ exposedField SFVec3f t 0 0 0
                                           exposedField SFRotation r 0 0 1 0 ]
        { Transform { set_translation IS t  rotation_changed IS r  scale IS t } }
        J { t 1 2 3 }""")
    body = scene.roots[0].body[0]
    assert "set_translation" not in body.fields and "rotation_changed" not in body.fields
    assert body.fields["translation"] == (0.0, 0.0, 0.0) and body.fields["scale"] == (1, 2, 3)


def test_x3d_inline_and_extern_proto_to_a_local_vrml_file(tmp_path):
    (tmp_path / "joint.wrl").write_text(HEAD + JOINT)
    (tmp_path / "part.x3d").write_text("<X3D><Scene><Shape DEF='S'><Box/></Shape></Scene></X3D>")
    model = tmp_path / "m.x3d"
    model.write_text("""<X3D><Scene>
      <ExternProtoDeclare name='Joint' url='"http://x.org/j.wrl#Joint" "joint.wrl#Joint"'>
        <field name='name' type='SFString' accessType='inputOutput'/>
      </ExternProtoDeclare>
      <ProtoInstance name='Joint' DEF='J'><fieldValue name='name' value='l_hip'/>
        <fieldValue name='children'><Inline url='"part.x3d"'/></fieldValue></ProtoInstance>
    </Scene></X3D>""")
    scene = parse_file(model)
    joint = scene.defs["J"]
    assert joint.fields["name"] == "l_hip" and joint.body[0].type == "Transform"
    inline = joint.fields["children"][0]
    assert inline.body[0].type == "Shape" and inline.body[0].fields["geometry"].type == "Box"
    assert joint.body[0].fields["children"][0] is inline
    assert any("refused network" in w for w in map(str, scene.diagnostics))


def test_x3d_classic_encoding_header_is_read_with_a_warning():
    scene = parse_string("#X3D V3.3 utf8\nPROFILE Immersive\nCOMPONENT H-Anim:1\n"
                         'META "title" "x"\nGroup {}', "c.x3dv")
    assert [n.type for n in scene.roots] == ["Group"]
    assert list(map(str, scene.diagnostics)) == [
        "c.x3dv:1:1: X3D classic encoding: read with the VRML97 grammar"]


def test_byte_order_mark_and_missing_files(tmp_path):
    assert parse_string("\ufeff" + HEAD + "Group {}").roots[0].type == "Group"
    with pytest.raises(SnhcError, match="cannot read"):
        parse_file(tmp_path / "absent.wrl")
    with pytest.raises(ParseError, match="max_bytes"):
        parse_string(HEAD + "Group {}", max_bytes=10)


def test_node_defaults_are_copied_per_instance():
    scene = parse_string(HEAD + """PROTO P [ field SFNode look Material { shininess 0.5 }
                                           field MFNode parts [ Box {} ] ]
        { Shape { appearance Appearance { material IS look }
                  geometry Group { children IS parts } } }
        P {}  P {}  P { parts [] }""")
    a, b, c = scene.roots
    assert a.fields["look"] is not b.fields["look"]
    assert a.fields["look"].fields["shininess"] == 0.5
    assert a.body[0].fields["appearance"].fields["material"] is a.fields["look"]
    assert a.fields["parts"][0] is not b.fields["parts"][0] and c.fields["parts"] == []
    assert scene.protos["P"].spec.fields["look"].default not in (a.fields["look"],
                                                                b.fields["look"])
