"""The standard node set (ISO/IEC 14772-1 VRML97 clause 6, plus X3D HAnim) with defaults.

The table below is written in a compact interface syntax: a node name (optionally followed
by `:container`, its default X3D containerField), then one line per field or event:
`f` field, `e` exposedField, `i` eventIn, `o` eventOut, the type, the name and the default in
VRML syntax. `+group` stands for the grouping-node fields and `+bbox`/`+interp` for the
bounding-box and interpolator fields.
"""

from __future__ import annotations

from functools import cache

import numpy as np

from snhc.content.vrml.fields import NODE_TYPES, default_value, parse_text, unquote
from snhc.content.vrml.scene import FieldDecl, NodeSpec

_LETTERS = {"f": "field", "e": "exposedField", "i": "eventIn", "o": "eventOut"}

_MACROS = {
    "+bbox": "f SFVec3f bboxCenter 0 0 0\nf SFVec3f bboxSize -1 -1 -1",
    "+group": "i MFNode addChildren\ni MFNode removeChildren\ne MFNode children []\n+bbox",
    "+interp": "i SFFloat set_fraction\ne MFFloat key []",
    "+trs": "e SFRotation rotation 0 0 1 0\ne SFVec3f scale 1 1 1\n"
            "e SFRotation scaleOrientation 0 0 1 0\ne SFVec3f translation 0 0 0",
}

_VRML97 = """
Anchor
 +group
 e SFString description ""
 e MFString parameter []
 e MFString url []
Appearance :appearance
 e SFNode material NULL
 e SFNode texture NULL
 e SFNode textureTransform NULL
AudioClip :source
 e SFString description ""
 e SFBool loop FALSE
 e SFFloat pitch 1
 e SFTime startTime 0
 e SFTime stopTime 0
 e MFString url []
 o SFTime duration_changed
 o SFBool isActive
Background
 i SFBool set_bind
 e MFFloat groundAngle []
 e MFColor groundColor []
 e MFString backUrl []
 e MFString bottomUrl []
 e MFString frontUrl []
 e MFString leftUrl []
 e MFString rightUrl []
 e MFString topUrl []
 e MFFloat skyAngle []
 e MFColor skyColor [0 0 0]
 o SFBool isBound
Billboard
 +group
 e SFVec3f axisOfRotation 0 1 0
Box :geometry
 f SFVec3f size 2 2 2
Collision
 +group
 e SFBool collide TRUE
 f SFNode proxy NULL
 o SFTime collideTime
Color :color
 e MFColor color []
ColorInterpolator
 +interp
 e MFColor keyValue []
 o SFColor value_changed
Cone :geometry
 f SFFloat bottomRadius 1
 f SFFloat height 2
 f SFBool side TRUE
 f SFBool bottom TRUE
Coordinate :coord
 e MFVec3f point []
CoordinateInterpolator
 +interp
 e MFVec3f keyValue []
 o MFVec3f value_changed
Cylinder :geometry
 f SFBool bottom TRUE
 f SFFloat height 2
 f SFFloat radius 1
 f SFBool side TRUE
 f SFBool top TRUE
CylinderSensor
 e SFBool autoOffset TRUE
 e SFFloat diskAngle 0.262
 e SFBool enabled TRUE
 e SFFloat maxAngle -1
 e SFFloat minAngle 0
 e SFFloat offset 0
 o SFBool isActive
 o SFRotation rotation_changed
 o SFVec3f trackPoint_changed
DirectionalLight
 e SFFloat ambientIntensity 0
 e SFColor color 1 1 1
 e SFVec3f direction 0 0 -1
 e SFFloat intensity 1
 e SFBool on TRUE
ElevationGrid :geometry
 i MFFloat set_height
 e SFNode color NULL
 e SFNode normal NULL
 e SFNode texCoord NULL
 f MFFloat height []
 f SFBool ccw TRUE
 f SFBool colorPerVertex TRUE
 f SFFloat creaseAngle 0
 f SFBool normalPerVertex TRUE
 f SFBool solid TRUE
 f SFInt32 xDimension 0
 f SFFloat xSpacing 1
 f SFInt32 zDimension 0
 f SFFloat zSpacing 1
Extrusion :geometry
 i MFVec2f set_crossSection
 i MFRotation set_orientation
 i MFVec2f set_scale
 i MFVec3f set_spine
 f SFBool beginCap TRUE
 f SFBool ccw TRUE
 f SFBool convex TRUE
 f SFFloat creaseAngle 0
 f MFVec2f crossSection [1 1, 1 -1, -1 -1, -1 1, 1 1]
 f SFBool endCap TRUE
 f MFRotation orientation [0 0 1 0]
 f MFVec2f scale [1 1]
 f SFBool solid TRUE
 f MFVec3f spine [0 0 0, 0 1 0]
Fog
 e SFColor color 1 1 1
 e SFString fogType "LINEAR"
 e SFFloat visibilityRange 0
 i SFBool set_bind
 o SFBool isBound
FontStyle :fontStyle
 f MFString family ["SERIF"]
 f SFBool horizontal TRUE
 f MFString justify ["BEGIN"]
 f SFString language ""
 f SFBool leftToRight TRUE
 f SFFloat size 1
 f SFFloat spacing 1
 f SFString style "PLAIN"
 f SFBool topToBottom TRUE
Group
 +group
ImageTexture :texture
 e MFString url []
 f SFBool repeatS TRUE
 f SFBool repeatT TRUE
IndexedFaceSet :geometry
 i MFInt32 set_colorIndex
 i MFInt32 set_coordIndex
 i MFInt32 set_normalIndex
 i MFInt32 set_texCoordIndex
 e SFNode color NULL
 e SFNode coord NULL
 e SFNode normal NULL
 e SFNode texCoord NULL
 f SFBool ccw TRUE
 f MFInt32 colorIndex []
 f SFBool colorPerVertex TRUE
 f SFBool convex TRUE
 f MFInt32 coordIndex []
 f SFFloat creaseAngle 0
 f MFInt32 normalIndex []
 f SFBool normalPerVertex TRUE
 f SFBool solid TRUE
 f MFInt32 texCoordIndex []
IndexedLineSet :geometry
 i MFInt32 set_colorIndex
 i MFInt32 set_coordIndex
 e SFNode color NULL
 e SFNode coord NULL
 f MFInt32 colorIndex []
 f SFBool colorPerVertex TRUE
 f MFInt32 coordIndex []
Inline
 e MFString url []
 +bbox
LOD
 e MFNode level []
 f SFVec3f center 0 0 0
 f MFFloat range []
Material :material
 e SFFloat ambientIntensity 0.2
 e SFColor diffuseColor 0.8 0.8 0.8
 e SFColor emissiveColor 0 0 0
 e SFFloat shininess 0.2
 e SFColor specularColor 0 0 0
 e SFFloat transparency 0
MovieTexture :texture
 e SFBool loop FALSE
 e SFFloat speed 1
 e SFTime startTime 0
 e SFTime stopTime 0
 e MFString url []
 f SFBool repeatS TRUE
 f SFBool repeatT TRUE
 o SFTime duration_changed
 o SFBool isActive
NavigationInfo
 i SFBool set_bind
 e MFFloat avatarSize [0.25, 1.6, 0.75]
 e SFBool headlight TRUE
 e SFFloat speed 1
 e MFString type ["WALK", "ANY"]
 e SFFloat visibilityLimit 0
 o SFBool isBound
Normal :normal
 e MFVec3f vector []
NormalInterpolator
 +interp
 e MFVec3f keyValue []
 o MFVec3f value_changed
OrientationInterpolator
 +interp
 e MFRotation keyValue []
 o SFRotation value_changed
PixelTexture :texture
 e SFImage image 0 0 0
 f SFBool repeatS TRUE
 f SFBool repeatT TRUE
PlaneSensor
 e SFBool autoOffset TRUE
 e SFBool enabled TRUE
 e SFVec2f maxPosition -1 -1
 e SFVec2f minPosition 0 0
 e SFVec3f offset 0 0 0
 o SFBool isActive
 o SFVec3f trackPoint_changed
 o SFVec3f translation_changed
PointLight
 e SFFloat ambientIntensity 0
 e SFVec3f attenuation 1 0 0
 e SFColor color 1 1 1
 e SFFloat intensity 1
 e SFVec3f location 0 0 0
 e SFBool on TRUE
 e SFFloat radius 100
PointSet :geometry
 e SFNode color NULL
 e SFNode coord NULL
PositionInterpolator
 +interp
 e MFVec3f keyValue []
 o SFVec3f value_changed
ProximitySensor
 e SFVec3f center 0 0 0
 e SFVec3f size 0 0 0
 e SFBool enabled TRUE
 o SFBool isActive
 o SFVec3f position_changed
 o SFRotation orientation_changed
 o SFTime enterTime
 o SFTime exitTime
ScalarInterpolator
 +interp
 e MFFloat keyValue []
 o SFFloat value_changed
Script
 e MFString url []
 f SFBool directOutput FALSE
 f SFBool mustEvaluate FALSE
Shape
 e SFNode appearance NULL
 e SFNode geometry NULL
Sound
 e SFVec3f direction 0 0 1
 e SFFloat intensity 1
 e SFVec3f location 0 0 0
 e SFFloat maxBack 10
 e SFFloat maxFront 10
 e SFFloat minBack 1
 e SFFloat minFront 1
 e SFFloat priority 0
 e SFNode source NULL
 f SFBool spatialize TRUE
Sphere :geometry
 f SFFloat radius 1
SphereSensor
 e SFBool autoOffset TRUE
 e SFBool enabled TRUE
 e SFRotation offset 0 1 0 0
 o SFBool isActive
 o SFRotation rotation_changed
 o SFVec3f trackPoint_changed
SpotLight
 e SFFloat ambientIntensity 0
 e SFVec3f attenuation 1 0 0
 e SFFloat beamWidth 1.570796
 e SFColor color 1 1 1
 e SFFloat cutOffAngle 0.785398
 e SFVec3f direction 0 0 -1
 e SFFloat intensity 1
 e SFVec3f location 0 0 0
 e SFBool on TRUE
 e SFFloat radius 100
Switch
 e MFNode choice []
 e SFInt32 whichChoice -1
Text :geometry
 e MFString string []
 e SFNode fontStyle NULL
 e MFFloat length []
 e SFFloat maxExtent 0
TextureCoordinate :texCoord
 e MFVec2f point []
TextureTransform :textureTransform
 e SFVec2f center 0 0
 e SFFloat rotation 0
 e SFVec2f scale 1 1
 e SFVec2f translation 0 0
TimeSensor
 e SFTime cycleInterval 1
 e SFBool enabled TRUE
 e SFBool loop FALSE
 e SFTime startTime 0
 e SFTime stopTime 0
 o SFTime cycleTime
 o SFFloat fraction_changed
 o SFBool isActive
 o SFTime time
TouchSensor
 e SFBool enabled TRUE
 o SFVec3f hitNormal_changed
 o SFVec3f hitPoint_changed
 o SFVec2f hitTexCoord_changed
 o SFBool isActive
 o SFBool isOver
 o SFTime touchTime
Transform
 +group
 e SFVec3f center 0 0 0
 +trs
Viewpoint
 i SFBool set_bind
 e SFFloat fieldOfView 0.785398
 e SFBool jump TRUE
 e SFRotation orientation 0 0 1 0
 e SFVec3f position 0 0 10
 f SFString description ""
 o SFTime bindTime
 o SFBool isBound
VisibilitySensor
 e SFVec3f center 0 0 0
 e SFBool enabled TRUE
 e SFVec3f size 0 0 0
 o SFTime enterTime
 o SFTime exitTime
 o SFBool isActive
WorldInfo
 f MFString info []
 f SFString title ""
"""

# X3D H-Anim nodes (ISO/IEC 19774, HAnim 2.0 field set as used in X3D 3.3/4.0).
_HANIM = """
HAnimHumanoid
 +bbox
 e SFVec3f center 0 0 0
 e MFString info []
 e MFNode joints []
 e SFInt32 loa -1
 e MFNode motions []
 e MFBool motionsEnabled []
 e SFString name ""
 e SFString skeletalConfiguration "BASIC"
 e MFNode segments []
 e MFNode sites []
 e MFNode skeleton []
 e MFNode skin []
 e SFNode skinCoord NULL
 e SFNode skinNormal NULL
 e SFNode skinBindingCoords NULL
 e SFNode skinBindingNormals NULL
 e MFVec3f jointBindingPositions []
 e MFRotation jointBindingRotations []
 e MFVec3f jointBindingScales []
 e SFString version ""
 e MFNode viewpoints []
 +trs
HAnimJoint
 +group
 e SFVec3f center 0 0 0
 e MFNode displacers []
 e SFRotation limitOrientation 0 0 1 0
 e MFFloat llimit []
 e SFString name ""
 e MFInt32 skinCoordIndex []
 e MFFloat skinCoordWeight []
 e MFFloat stiffness [0 0 0]
 e MFFloat ulimit []
 +trs
HAnimSegment
 +group
 e SFVec3f centerOfMass 0 0 0
 e SFNode coord NULL
 e MFNode displacers []
 e SFFloat mass 0
 e MFFloat momentsOfInertia [0 0 0 0 0 0 0 0 0]
 e SFString name ""
HAnimSite
 +group
 e SFVec3f center 0 0 0
 e SFString name ""
 +trs
HAnimDisplacer :displacers
 e MFInt32 coordIndex []
 e MFVec3f displacements []
 e SFString name ""
 e SFFloat weight 0
"""

# Fields X3D added to VRML97 nodes that appear in real files (besides `metadata`, which
# every X3D node has).
_X3D_EXTRA = """
Shape
 +bbox
Viewpoint
 e SFVec3f centerOfRotation 0 0 0
TimeSensor
 e SFTime pauseTime 0
 e SFTime resumeTime 0
 o SFTime elapsedTime
 o SFBool isPaused
Background
 e SFFloat transparency 0
NavigationInfo
 e MFString transitionType ["LINEAR"]
 e SFFloat transitionTime 1
TouchSensor
 e SFString description ""
ProximitySensor
 o SFVec3f centerOfRotation_changed
Collision
 e SFBool enabled TRUE
Switch
 e MFNode children []
LOD
 e MFNode children []
 f SFBool forceTransitions FALSE
 +bbox
IndexedFaceSet
 e MFNode attrib []
 e SFNode fogCoord NULL
Group
 f SFBool visible TRUE
Transform
 f SFBool visible TRUE
"""


def _expand(text: str) -> list[str]:
    lines: list[str] = []
    for raw in text.splitlines():
        line = raw.strip()
        if line in _MACROS:
            lines.extend(" " + sub.strip() for sub in _expand(_MACROS[line]))
        elif line:
            lines.append(raw if raw.startswith(" ") else line)
    return lines


def parse_specs(text: str, origin: str) -> dict[str, NodeSpec]:
    """Read a table in the compact syntax above into NodeSpecs."""
    specs: dict[str, NodeSpec] = {}
    spec = NodeSpec("", {}, {})  # replaced by the first node line of the table

    def no_warnings(message: str, pos: int) -> None:
        raise AssertionError(f"{origin}: {message}")

    for line in _expand(text):
        if not line.startswith(" "):
            name, _, container = line.partition(" :")
            spec = specs[name] = NodeSpec(name, {}, {}, container or "children")
            continue
        kind, ftype, fname, *default = line.split(None, 3)
        if ftype in NODE_TYPES or not default:
            value = default_value(ftype)
        elif ftype == "SFString":
            value = unquote(default[0])
        else:
            value = parse_text(default[0], ftype, origin, no_warnings)
            if isinstance(value, np.ndarray):
                value.flags.writeable = False  # shared by every node of this type
        decl = FieldDecl(_LETTERS[kind], ftype, fname, value)
        (spec.fields if kind in "fe" else spec.events)[fname] = decl
    return specs


@cache
def vrml97_specs() -> dict[str, NodeSpec]:
    return parse_specs(_VRML97, "vrml97 node table")


@cache
def x3d_specs() -> dict[str, NodeSpec]:
    """VRML97 specs widened with the X3D additions and the HAnim nodes."""
    specs = {name: NodeSpec(s.name, dict(s.fields), dict(s.events), s.container)
             for name, s in vrml97_specs().items()}
    for name, extra in parse_specs(_X3D_EXTRA, "x3d node table").items():
        specs[name].fields.update(extra.fields)
        specs[name].events.update(extra.events)
    specs.update(parse_specs(_HANIM, "hanim node table"))
    return specs
