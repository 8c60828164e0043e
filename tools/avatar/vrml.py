"""The avatar as an H-Anim 1.1 VRML 2.0 file (the H-Anim PROTOs declared in the file)."""

from __future__ import annotations

from snhc.content.geometry import Mesh
from snhc.tools.avatar.figure import LICENCE, MATERIALS, NAME, Piece
from snhc.tools.avatar.skeleton import JointDef, skeleton

# --- VRML 2.0 ----------------------------------------------------------------------------------

PROTOS = """\
PROTO Joint [
  exposedField SFVec3f    center           0 0 0
  exposedField MFNode     children         []
  exposedField MFFloat    llimit           []
  exposedField SFRotation limitOrientation 0 0 1 0
  exposedField SFString   name             ""
  exposedField SFRotation rotation         0 0 1 0
  exposedField SFVec3f    scale            1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFFloat    stiffness        [ 0 0 0 ]
  exposedField SFVec3f    translation      0 0 0
  exposedField MFFloat    ulimit           []
]
{
  Transform {
    center IS center
    children IS children
    rotation IS rotation
    scale IS scale
    scaleOrientation IS scaleOrientation
    translation IS translation
  }
}

PROTO Segment [
  field        SFVec3f  bboxCenter       0 0 0
  field        SFVec3f  bboxSize         -1 -1 -1
  exposedField SFVec3f  centerOfMass     0 0 0
  exposedField MFNode   children         []
  exposedField SFNode   coord            NULL
  exposedField MFNode   displacers       []
  exposedField SFFloat  mass             0
  exposedField MFFloat  momentsOfInertia [ 0 0 0 0 0 0 0 0 0 ]
  exposedField SFString name             ""
  eventIn      MFNode   addChildren
  eventIn      MFNode   removeChildren
]
{
  Group {
    addChildren IS addChildren
    bboxCenter IS bboxCenter
    bboxSize IS bboxSize
    children IS children
    removeChildren IS removeChildren
  }
}

PROTO Site [
  exposedField MFNode   children    []
  exposedField SFString name        ""
  exposedField SFVec3f  translation 0 0 0
  eventIn      MFNode   addChildren
  eventIn      MFNode   removeChildren
]
{
  Transform {
    addChildren IS addChildren
    children IS children
    removeChildren IS removeChildren
    translation IS translation
  }
}

PROTO Humanoid [
  field        SFVec3f    bboxCenter       0 0 0
  field        SFVec3f    bboxSize         -1 -1 -1
  exposedField SFVec3f    center           0 0 0
  exposedField MFNode     humanoidBody     []
  exposedField MFString   info             []
  exposedField MFNode     joints           []
  exposedField SFString   name             ""
  exposedField SFRotation rotation         0 0 1 0
  exposedField SFVec3f    scale            1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFNode     segments         []
  exposedField MFNode     sites            []
  exposedField SFVec3f    translation      0 0 0
  exposedField SFString   version          "1.1"
  exposedField MFNode     viewpoints       []
]
{
  Transform {
    bboxCenter IS bboxCenter
    bboxSize IS bboxSize
    center IS center
    rotation IS rotation
    scale IS scale
    scaleOrientation IS scaleOrientation
    translation IS translation
    children [
      Group { children IS viewpoints }
      Group { children IS humanoidBody }
    ]
  }
}
"""


def _num(v: float) -> str:
    text = f"{v:.4f}".rstrip("0").rstrip(".")  # 0.1 mm, the precision of the centre table
    return "0" if text in ("-0", "") else text


def _vec(v) -> str:
    return " ".join(_num(float(x)) for x in v)


def _material_node(name: str, used: set[str]) -> str:
    if name in used:
        return f"USE {name}"
    used.add(name)
    diffuse, specular, shininess = MATERIALS[name]
    return (f"DEF {name} Material {{ diffuseColor {_vec(diffuse)} specularColor "
            f"{_vec(specular)} shininess {_num(shininess)} ambientIntensity 0.3 }}")


def _rows(items: list[str], per_line: int) -> str:
    return ",\n".join(", ".join(items[i : i + per_line]) for i in range(0, len(items), per_line))


def _shape(material: str, mesh: Mesh, used: set[str], pad: str) -> list[str]:
    points = _rows([_vec(p) for p in mesh.positions], 4)
    index = _rows([f"{a} {b} {c} -1" for a, b, c in mesh.triangles.tolist()], 6)
    return [
        f"{pad}Shape {{",
        f"{pad}  appearance Appearance {{ material {_material_node(material, used)} }}",
        f"{pad}  geometry IndexedFaceSet {{",
        f"{pad}    creaseAngle 3.0",
        f"{pad}    coord Coordinate {{ point [",
        points,
        f"{pad}    ] }}",
        f"{pad}    coordIndex [",
        index,
        f"{pad}    ]",
        f"{pad}  }}",
        f"{pad}}}",
    ]


def vrml_text(pieces: list[Piece]) -> str:
    """The avatar as an H-Anim 1.1 VRML 2.0 file."""
    joints = [j for j in skeleton() if not j.site]
    sites = {j.name: j for j in skeleton() if j.site}
    children: dict[str | None, list[JointDef]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)
    by_joint: dict[str, list[Piece]] = {}
    for p in pieces:
        by_joint.setdefault(p.joint, []).append(p)
    used: set[str] = set()

    def joint_lines(j: JointDef, depth: int) -> list[str]:
        pad = "  " * depth
        out = [f"{pad}DEF hanim_{j.name} Joint {{", f'{pad}  name "{j.name}"',
               f"{pad}  center {_vec(j.center)}", f"{pad}  children ["]
        for p in by_joint.get(j.name, []):
            out += [f"{pad}    DEF hanim_{p.name} Segment {{", f'{pad}      name "{p.name}"',
                    f"{pad}      children ["]
            for material, mesh in p.shapes:
                out += _shape(material, mesh, used, pad + "        ")
            for s in p.sites:
                out += [f"{pad}        DEF hanim_{s} Site {{ name \"{s}\" translation "
                        f"{_vec(sites[s].center)} }}"]
            out += [f"{pad}      ]", f"{pad}    }}"]
        for child in children.get(j.name, []):
            out += joint_lines(child, depth + 2)
        return out + [f"{pad}  ]", f"{pad}}}"]

    def uses(names: list[str]) -> str:
        return ",\n".join(f"    USE hanim_{n}" for n in names)

    site_names = [s for p in pieces for s in p.sites]
    lines = [
        "#VRML V2.0 utf8",
        f"# {NAME}: an H-Anim 1.1 humanoid written by tools/make_avatar.py (do not edit).",
        "# Joint centres: the H-Anim default joint centres. Units: metres.",
        f"# {LICENCE}",
        "",
        PROTOS,
        f'WorldInfo {{ title "{NAME}" }}',
        "",
        "DEF Humanoid Humanoid {",
        f'  name "{NAME}"',
        '  version "1.1"',
        f'  info [ "authorName=snhc project" "copyright={LICENCE}" "humanoidVersion={NAME}" ]',
        "  humanoidBody [",
        *joint_lines(children[None][0], 2),
        "  ]",
        "  joints [",
        uses([j.name for j in joints]),
        "  ]",
        "  segments [",
        uses([p.name for p in pieces]),
        "  ]",
        "  sites [",
        uses(site_names),
        "  ]",
        '  viewpoints [ Viewpoint { position 0 1 3.2 description "front" } ]',
        "}",
    ]
    return "\n".join(lines) + "\n"


