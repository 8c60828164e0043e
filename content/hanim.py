"""Scene → Body: find the H-Anim humanoid, its joints, segments and sites, and flatten the
geometry into the body (rest) frame.

The H-Anim nodes are read by their meaning, not through their PROTO bodies, so H-Anim 1.0/1.1
PROTOs, EXTERNPROTOs whose body is unavailable, and native X3D HAnim nodes all work alike:

* a Joint is a Transform (`translation`, `rotation`, `center`, `scale`, `scaleOrientation`);
  its centre in the body frame is `parent · (translation + center)`, which covers both the
  1.1 style (global `center`, as Nancy and joe) and the parent-relative style (SphereMan puts
  the offset in `translation`);
* a Segment is a Group whose geometry, through every nested Transform, LOD, Switch, Inline
  and Site, is flattened into the body frame and bound to the nearest enclosing Joint;
* a Site is a Transform: its geometry belongs to the segment that holds it;
* an X3D/HAnim 2001 seamless skin (`skinCoord` + `skin` on the Humanoid, `skinCoordIndex` and
  `skinCoordWeight` on the joints) becomes skinned segments with up to four weights a vertex.

Joint names are resolved through `content.names`; every renaming is reported in `mapped`.
See docs/hanim-extraction.md.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from snhc.content import geometry
from snhc.content.errors import ParseError, SnhcError
from snhc.content.model import Body, Joint, Material, Segment
from snhc.content.names import (
    STANDARD_SITES,
    segment_joint,
    standard_joint_name,
    standard_segment_name,
)
from snhc.content.vrml.scene import Node, Scene

HUMANOID = {"Humanoid", "HAnimHumanoid"}
JOINT = {"Joint", "HAnimJoint"}
SEGMENT = {"Segment", "HAnimSegment"}
SITE = {"Site", "HAnimSite"}
_GROUPS = {"Group", "Collision", "Anchor", "Billboard", "StaticGroup", "CADPart", "CADAssembly"}
_PRIMITIVES = {"Box", "Sphere", "Cylinder", "Cone"}
MAX_INFLUENCES = 4
# USE inside USE can make a small file describe an exponential tree (DEF G2 Group { children
# [USE G1 USE G1] } ...): the walk stops there. Real models: under 200 nodes and 100 shapes.
MAX_VISITS = 1_000_000
MAX_SHAPES = 20_000
MAX_SKIN_CELLS = 100_000_000  # skin points x joints (BoxMan: 224 x 17)
_SKIN_BLOCK = 1 << 22  # table cells per block of rows


@dataclass
class Extraction:
    """The body and the report of how it was found."""

    body: Body
    mapped: dict[str, str] = field(default_factory=dict)  # source name -> standard name
    warnings: list[str] = field(default_factory=list)
    stats: dict[str, float] = field(default_factory=dict)
    sites: list[Site] = field(default_factory=list)


@dataclass
class Site:
    """An H-Anim Site: a named landmark (end effector, viewpoint mount) on a joint."""

    name: str  # the standard site name when it resolves, else as written
    joint: int  # index of the enclosing joint (-1 outside the skeleton)
    position: np.ndarray  # (3,) the site's origin in the body frame


def _site_name(node: Node) -> str:
    written = str(_get(node, "name", "") or "") or (node.def_name or "site")
    bare = written[len("hanim_") :] if written.lower().startswith("hanim_") else written
    return bare if bare in STANDARD_SITES else written


# --- transforms ------------------------------------------------------------------------------


def _get(node: Node, name: str, default):
    """A field value; EXTERNPROTO interfaces carry no defaults, so None means the default."""
    value = node.fields.get(name)
    return default if value is None else value


def rotation_matrix(rotation) -> np.ndarray:
    """3x3 matrix of a VRML SFRotation (axis x y z, angle in radians)."""
    x, y, z, angle = (float(v) for v in rotation)
    norm = math.sqrt(x * x + y * y + z * z)
    if norm < 1e-12 or angle == 0.0:
        return np.eye(3)
    x, y, z = x / norm, y / norm, z / norm
    c, s, t = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    return np.array(
        [
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
        ]
    )


def _affine(lin: np.ndarray | None = None, shift=None) -> np.ndarray:
    m = np.eye(4)
    if lin is not None:
        m[:3, :3] = lin
    if shift is not None:
        m[:3, 3] = shift
    return m


def transform_matrix(node: Node) -> np.ndarray:
    """T · C · R · SR · S · SR⁻¹ · C⁻¹, the VRML Transform order (ISO/IEC 14772-1 6.52)."""
    t = np.asarray(_get(node, "translation", (0, 0, 0)), float)
    c = np.asarray(_get(node, "center", (0, 0, 0)), float)
    r = rotation_matrix(_get(node, "rotation", (0, 0, 1, 0)))
    sr = rotation_matrix(_get(node, "scaleOrientation", (0, 0, 1, 0)))
    scale = np.asarray(_get(node, "scale", (1, 1, 1)), float)
    # VRML requires scale > 0; a zero is an unset EXTERNPROTO field (its type default).
    s = np.diag(np.where(scale == 0, 1.0, scale))
    lin = r @ sr @ s @ sr.T
    return _affine(lin, t + c - lin @ c)


# --- the walk --------------------------------------------------------------------------------


@dataclass
class _Piece:
    mesh: geometry.Mesh
    material: int
    skin_coord: Node | None = None  # the Coordinate node the mesh indexes, for skinning


@dataclass
class _SegmentRec:
    name: str
    joint: int
    pieces: list[_Piece] = field(default_factory=list)


@dataclass
class _JointRec:
    node: Node
    name: str
    parent: int
    center: np.ndarray
    source_name: str = ""


class _Walker:
    def __init__(self, warnings: list[str]) -> None:
        self.warnings = warnings
        self.joints: list[_JointRec] = []
        self.segments: list[_SegmentRec] = []
        self.loose: dict[int, _SegmentRec] = {}  # geometry directly under a joint
        self.materials: list[Material] = []
        self._material_keys: dict[tuple, int] = {}
        self.mapped: dict[str, str] = {}
        self.sites: list[Site] = []
        self.shapes = 0
        self.visits = 0
        self._meshes: dict[int, tuple[geometry.Mesh | None, Node | None]] = {}
        self.two_sided = 0
        self.skipped: dict[str, int] = {}
        self._seen_joints: set[int] = set()
        self._joint_names: set[str] = set()
        self.found: set[int] = set()  # ids of the Joint and Segment nodes used

    # joints, segments, sites ------------------------------------------------------------------
    def joint(self, node: Node, m: np.ndarray, parent: int) -> None:
        if id(node) in self._seen_joints:
            self.warnings.append(f"joint {_label(node)} is USEd twice; the second copy ignored")
            return
        self._seen_joints.add(id(node))
        self.found.add(id(node))
        t = np.asarray(_get(node, "translation", (0, 0, 0)), float)
        c = np.asarray(_get(node, "center", (0, 0, 0)), float)
        center = _finite((m @ np.r_[t + c, 1.0])[:3], node)
        name, source = self._joint_name(node)
        index = len(self.joints)
        self.joints.append(_JointRec(node, name, parent, center, source))
        self._joint_names.add(name)
        m_joint = m @ transform_matrix(node)
        for child in _get(node, "children", []):
            self.visit(child, m_joint, index, None)

    def _joint_name(self, node: Node) -> tuple[str, str]:
        written = str(_get(node, "name", "") or "")
        taken = self._joint_names
        for source in (written, node.def_name or ""):
            std = standard_joint_name(source) if source else None
            if std and std not in taken:
                if source != std:
                    self.mapped[source] = std
                    if source == node.def_name and written and written != source:
                        self.warnings.append(
                            f"joint name {written!r} is not standard; "
                            f"used DEF {node.def_name} → {std}"
                        )
                return std, (source if source != std else "")
        raw = written or node.def_name or f"joint{len(self.joints)}"
        if raw in taken:
            raw = f"{raw}_{len(self.joints)}"
            self.warnings.append(f"duplicate joint name {written!r}; renamed {raw!r}")
        else:
            self.warnings.append(f"joint {raw!r} has no standard H-Anim name; kept as written")
        return raw, ""

    def segment(self, node: Node, m: np.ndarray, joint: int) -> None:
        self.found.add(id(node))
        rec = _SegmentRec(self._segment_name(node, joint), joint)
        self.segments.append(rec)
        for child in _get(node, "children", []):
            self.visit(child, m, joint, rec)

    def _segment_name(self, node: Node, joint: int) -> str:
        written = str(_get(node, "name", "") or "")
        def_std = standard_segment_name(node.def_name) if node.def_name else None
        for source in (written, node.def_name or ""):
            std = standard_segment_name(source) if source else None
            if std:
                if source != std and source != node.def_name:
                    self.mapped[source] = std
                if def_std and written and def_std != std and source == written:
                    self.warnings.append(
                        f"segment DEF {node.def_name} is named {written!r}; "
                        f"the name field is used"
                        + (f" (it hangs from {self.joints[joint].name})" if joint >= 0 else "")
                    )
                expected = segment_joint(std)
                if expected and joint >= 0 and self.joints[joint].name != expected:
                    self.warnings.append(
                        f"segment {std!r} hangs from {self.joints[joint].name!r}; "
                        f"H-Anim puts it under {expected!r} (bound where the file puts it)"
                    )
                return std
        raw = written or node.def_name or f"segment{len(self.segments)}"
        self.warnings.append(f"segment {raw!r} has no standard H-Anim name; kept as written")
        return raw

    # generic nodes ----------------------------------------------------------------------------
    def visit(self, node: Node | None, m: np.ndarray, joint: int, seg: _SegmentRec | None):
        if node is None:
            return
        self.visits += 1
        if self.visits > MAX_VISITS:
            raise ParseError(f"the humanoid expands to more than {MAX_VISITS:,} nodes through "
                             "USE (MAX_VISITS)", *node.loc)
        kind = node.type
        if kind in JOINT:
            self.joint(node, m, joint)
        elif kind in SEGMENT:
            if seg is not None:
                self.warnings.append(f"segment {_label(node)} nested in a segment")
            self.segment(node, m, joint)
        elif kind in SITE:
            m_site = _finite(m @ transform_matrix(node), node)
            self.sites.append(Site(_site_name(node), joint, m_site[:3, 3].copy()))
            self._children(_get(node, "children", []), m_site, joint, seg)
        elif kind == "Transform":
            if _get(node, "visible", True):
                self._children(_get(node, "children", []), m @ transform_matrix(node), joint, seg)
        elif kind in _GROUPS:
            if _get(node, "visible", True):
                self._children(_get(node, "children", []), m, joint, seg)
        elif kind == "LOD":  # the most detailed level is what a close viewer shows
            levels = _get(node, "level", []) or _get(node, "children", [])
            self.visit(levels[0] if levels else None, m, joint, seg)
        elif kind == "Switch":
            choices = _get(node, "choice", []) or _get(node, "children", [])
            which = int(_get(node, "whichChoice", -1))
            self.visit(choices[which] if 0 <= which < len(choices) else None, m, joint, seg)
        elif kind == "Inline":
            if node.body:
                self._children(node.body, m, joint, seg)
            else:  # the parser has already warned about the missing file
                self.skipped["Inline"] = self.skipped.get("Inline", 0) + 1
        elif kind == "Shape":
            self.shape(node, m, joint, seg)
        elif node.proto is not None and node.body:  # any other PROTO: its first body node
            self.visit(node.body[0], m, joint, seg)

    def _children(self, nodes, m, joint, seg) -> None:
        for child in nodes or []:
            self.visit(child, m, joint, seg)

    def _warn_once(self, message: str) -> None:
        if message not in self.warnings:
            self.warnings.append(message)

    # geometry ---------------------------------------------------------------------------------
    def shape(self, node: Node, m: np.ndarray, joint: int, seg: _SegmentRec | None) -> None:
        geom = _get(node, "geometry", None)
        if geom is None:
            return
        if seg is None:
            if joint < 0:
                self._warn_once("geometry outside every joint is bound to the root joint")
            seg = self._loose(max(joint, 0))
        if id(geom) not in self._meshes:  # a USEd geometry is triangulated once
            self._meshes[id(geom)] = self.mesh(geom, seg.name)
        mesh, coord = self._meshes[id(geom)]
        if mesh is None:
            return
        if geom.type == "IndexedFaceSet" and not _get(geom, "solid", True):
            self.two_sided += 1  # the renderer draws both faces (no culling): nothing to add
        self.shapes += 1
        if self.shapes > MAX_SHAPES:
            raise ParseError(f"the humanoid has more than {MAX_SHAPES:,} shapes (MAX_SHAPES)",
                             *node.loc)
        _finite(m, node)
        placed = mesh.transformed(m)
        _finite(placed.positions, node)
        seg.pieces.append(_Piece(placed, self.material(node), coord))

    def _loose(self, joint: int) -> _SegmentRec:
        if joint not in self.loose:
            name = f"{self.joints[joint].name}_geometry" if self.joints else "geometry"
            self.loose[joint] = _SegmentRec(name, joint)
            self.warnings.append(f"geometry directly under joint outside a Segment → {name!r}")
        return self.loose[joint]

    def mesh(self, geom: Node, where: str) -> tuple[geometry.Mesh | None, Node | None]:
        kind = geom.type
        if kind == "IndexedFaceSet":
            coord = _get(geom, "coord", None)
            points = _get(coord, "point", None) if coord is not None else None
            if points is None or len(points) == 0:
                return None, None
            normal = _get(geom, "normal", None)
            vectors = _get(normal, "vector", None) if normal is not None else None
            found: list[str] = []
            mesh = geometry.indexed_face_set(
                points,
                _get(geom, "coordIndex", []),
                ccw=bool(_get(geom, "ccw", True)),
                crease_angle=float(_get(geom, "creaseAngle", 0.0)),
                normals=vectors,
                normal_index=_get(geom, "normalIndex", None),
                normal_per_vertex=bool(_get(geom, "normalPerVertex", True)),
                warnings=found,
            )
            self.warnings += [f"segment {where!r}: {w}" for w in found]
            return mesh, coord
        if kind in _PRIMITIVES:
            return _primitive(geom), None
        self.skipped[kind] = self.skipped.get(kind, 0) + 1
        self._warn_once(f"{kind} geometry is not supported; skipped")
        return None, None

    def material(self, shape: Node) -> int:
        appearance = _get(shape, "appearance", None)
        mat = _get(appearance, "material", None) if appearance is not None else None
        if mat is None:
            value = Material(name="default")
        else:
            value = Material(
                name=mat.def_name or "",
                diffuse=_color(_get(mat, "diffuseColor", (0.8, 0.8, 0.8))),
                specular=_color(_get(mat, "specularColor", (0, 0, 0))),
                emissive=_color(_get(mat, "emissiveColor", (0, 0, 0))),
                ambient_intensity=float(_get(mat, "ambientIntensity", 0.2)),
                shininess=float(_get(mat, "shininess", 0.2)),
                transparency=float(_get(mat, "transparency", 0.0)),
            )
        key = (
            value.diffuse,
            value.specular,
            value.emissive,
            value.ambient_intensity,
            value.shininess,
            value.transparency,
        )
        if key not in self._material_keys:
            value.name = value.name or f"material{len(self.materials)}"
            self._material_keys[key] = len(self.materials)
            self.materials.append(value)
        return self._material_keys[key]


def _color(value) -> tuple[float, float, float]:
    r, g, b = (float(v) for v in value)
    return (r, g, b)


def _primitive(geom: Node) -> geometry.Mesh:
    kind = geom.type
    if kind == "Box":
        return geometry.box(tuple(_get(geom, "size", (2, 2, 2))))
    if kind == "Sphere":
        return geometry.sphere(float(_get(geom, "radius", 1.0)))
    if kind == "Cylinder":
        return geometry.cylinder(
            float(_get(geom, "radius", 1.0)),
            float(_get(geom, "height", 2.0)),
            side=bool(_get(geom, "side", True)),
            top=bool(_get(geom, "top", True)),
            bottom=bool(_get(geom, "bottom", True)),
        )
    return geometry.cone(
        float(_get(geom, "bottomRadius", 1.0)),
        float(_get(geom, "height", 2.0)),
        side=bool(_get(geom, "side", True)),
        bottom=bool(_get(geom, "bottom", True)),
    )


_LARGEST = float(np.finfo(np.float32).max)  # a Body holds float32 positions


def _finite(values: np.ndarray, node: Node) -> np.ndarray:
    """`values`, if every number fits a float32: huge scales and translations overflow."""
    if not (np.abs(values) <= _LARGEST).all():  # also false for nan
        raise ParseError(f"{node.type}: coordinates overflow here (scale or translation too "
                         "large)", *node.loc)
    return values


def _label(node: Node) -> str:
    return node.def_name or str(_get(node, "name", "")) or node.type


# --- finding the humanoid ----------------------------------------------------------------------


def find_humanoids(scene: Scene) -> list[Node]:
    """Every Humanoid / HAnimHumanoid node in the scene, in file order."""
    return [n for n in scene.walk() if n.type in HUMANOID]


def _top_joints(scene: Scene) -> list[Node]:
    """Joints not inside another joint (for a file without a Humanoid node)."""
    inner: set[int] = set()
    joints = [n for n in scene.walk() if n.type in JOINT]
    for j in joints:
        stack = list(_get(j, "children", []))
        while stack:
            n = stack.pop()
            if n is None or id(n) in inner:
                continue
            inner.add(id(n))
            stack.extend(n.children_nodes())
    return [j for j in joints if id(j) not in inner]


def _humanoid_body(humanoid: Node) -> list[Node]:
    """The skeleton: `humanoidBody` (H-Anim 1.x) and/or `skeleton` (HAnim 2001, X3D)."""
    out, seen = [], set()
    for name in ("humanoidBody", "skeleton"):
        for node in _get(humanoid, name, []) or []:
            if node is not None and id(node) not in seen:
                seen.add(id(node))
                out.append(node)
    return out


# --- seamless skin -----------------------------------------------------------------------------


def _skin_weights(walker: _Walker, coord: Node, num_points: int) -> tuple[np.ndarray, ...]:
    """Per skin point, the MAX_INFLUENCES strongest (joint, weight) pairs, normalised."""
    njoints = max(len(walker.joints), 1)
    if num_points * njoints > MAX_SKIN_CELLS:
        raise ParseError(f"skin of {num_points:,} points and {njoints:,} joints is too large "
                         f"(over {MAX_SKIN_CELLS:,} point-joint pairs)", *coord.loc)
    points, joints, values = [np.zeros(0, np.int64)], [np.zeros(0, np.int64)], [np.zeros(0)]
    for j, rec in enumerate(walker.joints):
        index = np.asarray(_get(rec.node, "skinCoordIndex", []), np.int64).reshape(-1)
        weight = np.asarray(_get(rec.node, "skinCoordWeight", []), float).reshape(-1)
        if len(index) == 0:
            continue
        if len(weight) == 1:
            weight = np.full(len(index), weight[0])
        elif len(weight) != len(index):
            walker.warnings.append(f"joint {rec.name}: skinCoordWeight length mismatch")
            weight = np.resize(weight, len(index)) if len(weight) else np.ones(len(index))
        ok = (index >= 0) & (index < num_points)
        points.append(index[ok])
        joints.append(np.full(int(ok.sum()), j))
        values.append(weight[ok])
    point, joint, value = (np.concatenate(a) for a in (points, joints, values))
    order = np.argsort(point, kind="stable")
    point, joint, value = point[order], joint[order], value[order]
    k = min(MAX_INFLUENCES, njoints)
    top, w = np.zeros((num_points, k), np.int64), np.zeros((num_points, k))
    # The (point x joint) table in blocks of rows: memory stays bounded for a large skin.
    rows = max(1, _SKIN_BLOCK // njoints)
    for lo in range(0, num_points, rows):
        hi = min(num_points, lo + rows)
        a, b = np.searchsorted(point, [lo, hi])
        block = np.zeros((hi - lo, njoints))
        np.add.at(block, (point[a:b] - lo, joint[a:b]), value[a:b])
        top[lo:hi] = np.argsort(-block, axis=1, kind="stable")[:, :k]
        w[lo:hi] = np.take_along_axis(block, top[lo:hi], axis=1)
    total = w.sum(axis=1, keepdims=True)
    unbound = total[:, 0] <= 0
    if unbound.any():
        walker.warnings.append(f"{int(unbound.sum())} skin point(s) have no joint; bound to root")
        top[unbound] = 0
        w[unbound] = 0
        w[unbound, 0] = 1.0
        total[unbound] = 1.0
    w = w / total
    pad = MAX_INFLUENCES - k
    return np.pad(top, ((0, 0), (0, pad))), np.pad(w, ((0, 0), (0, pad)))


def _skin(walker: _Walker, humanoid: Node, m: np.ndarray) -> list[Segment]:
    coord = _get(humanoid, "skinCoord", None)
    skin = _get(humanoid, "skin", []) or []
    if coord is None or not skin:
        return []
    points = _get(coord, "point", None)
    if points is None or len(points) == 0:
        return []
    rec = _SegmentRec("skin", 0)
    before = len(walker.segments)
    for node in skin:
        walker.visit(node, m, 0, rec)
    del walker.segments[before:]
    joints_of, weights_of = _skin_weights(walker, coord, len(points))
    out = []
    for k, piece in enumerate(rec.pieces):
        mesh = piece.mesh
        if piece.skin_coord is not coord:
            walker.warnings.append("a skin shape does not use skinCoord; bound rigidly to root")
            out.append(_segment(f"skin{k}", 0, piece.material, mesh))
            continue
        sj, sw = joints_of[mesh.source], weights_of[mesh.source]
        dominant = int(np.bincount(sj[:, 0], minlength=1).argmax())
        out.append(_segment(f"skin{k}", dominant, piece.material, mesh, sj, sw))
    return out


# --- assembling the body -----------------------------------------------------------------------


def _segment(name, joint, material, mesh, skin_joints=None, skin_weights=None) -> Segment:
    return Segment(
        name=name,
        joint=joint,
        material=material,
        positions=mesh.positions.astype(np.float32),
        normals=mesh.normals.astype(np.float32),
        triangles=mesh.triangles.astype(np.uint32),
        face_normals=mesh.face_normals.astype(np.float32),
        skin_joints=None if skin_joints is None else skin_joints.astype(np.uint16),
        skin_weights=None if skin_weights is None else skin_weights.astype(np.float32),
    )


def _rigid_segments(rec: _SegmentRec) -> list[Segment]:
    """One Segment per material of an H-Anim segment (a piece keeps one material)."""
    by_material: dict[int, list[geometry.Mesh]] = {}
    for piece in rec.pieces:
        by_material.setdefault(piece.material, []).append(piece.mesh)
    if not by_material:  # an empty segment (e.g. its Inline was not found) still exists
        return [_segment(rec.name, rec.joint, 0, geometry.empty_mesh())]
    out = []
    for k, (material, meshes) in enumerate(by_material.items()):
        name = rec.name if k == 0 else f"{rec.name}.{k + 1}"
        out.append(_segment(name, rec.joint, material, geometry.concat(meshes)))
    return out


def extract(scene: Scene, name: str | None = None) -> Extraction:
    """The Body of the scene's (first) humanoid, with names mapped and a report."""
    with np.errstate(over="ignore", invalid="ignore"):  # `_finite` reports what overflows
        return _extract(scene, name)


def _extract(scene: Scene, name: str | None) -> Extraction:
    warnings: list[str] = []
    walker = _Walker(warnings)
    humanoids = find_humanoids(scene)
    if len(humanoids) > 1:
        warnings.append(f"{len(humanoids)} humanoids in the file; the first is used")
    humanoid = humanoids[0] if humanoids else None
    if humanoid is not None:
        m = transform_matrix(humanoid)
        roots = _humanoid_body(humanoid)
    else:
        m, roots = np.eye(4), _top_joints(scene)
        if roots:
            warnings.append("no Humanoid node; using the top-level Joint nodes")
    for node in roots:
        walker.visit(node, m, -1, None)
    if not walker.joints:
        raise SnhcError(f"{scene.file}: no H-Anim humanoid (no Humanoid or Joint node) found")
    if sum(1 for j in walker.joints if j.parent < 0) > 1:
        warnings.append("the skeleton has more than one root joint")
    if "HumanoidRoot" not in {j.name for j in walker.joints}:
        warnings.append("no HumanoidRoot joint: root translation BAPs have nothing to move")

    if walker.skipped.get("Inline"):
        warnings.append(
            f"{walker.skipped['Inline']} Inline file(s) not found: their geometry is missing"
        )
    declared = _declared(scene)
    for kind, count in (("Joint", len(walker.joints)), ("Segment", len(walker.segments))):
        extra = [n for n in declared[kind] if id(n) not in walker.found]
        if extra:
            names = ", ".join(_label(n) for n in extra[:3])
            warnings.append(
                f"{len(extra)} of the file's {len(declared[kind])} {kind} nodes are outside the "
                f"humanoid's skeleton and ignored (e.g. {names}); {count} used"
            )
    segments = [s for rec in walker.segments for s in _rigid_segments(rec)]
    segments += [s for rec in walker.loose.values() for s in _rigid_segments(rec)]
    if humanoid is not None:
        segments += _skin(walker, humanoid, m)
    warnings += _placement_warnings(segments, walker.joints)
    materials = walker.materials or [Material()]
    body = Body(
        name=name or _humanoid_name(humanoid, scene),
        joints=[Joint(j.name, j.parent, j.center, j.source_name) for j in walker.joints],
        segments=segments,
        materials=materials,
    )
    stats = {
        "joints": len(body.joints),
        "segments": len(walker.segments),
        "joint_nodes": len(declared["Joint"]),
        "segment_nodes": len(declared["Segment"]),
        "pieces": len(segments),
        "skinned": sum(1 for s in segments if s.skin_joints is not None),
        "sites": len(walker.sites),
        "shapes": walker.shapes,
        "two_sided": walker.two_sided,
        "vertices": sum(len(s.positions) for s in segments),
        "triangles": sum(len(s.triangles) for s in segments),
        "materials": len(materials),
        "mapped": len(walker.mapped),
        **{f"skipped_{k}": v for k, v in sorted(walker.skipped.items())},
    }
    return Extraction(body, dict(walker.mapped), warnings, stats, walker.sites)


def _placement_warnings(segments: list[Segment], joints: list[_JointRec]) -> list[str]:
    """Rigid segments lying far from the joint they move with (a likely authoring error)."""
    pts = [s.positions for s in segments if len(s.positions)]
    if not pts:
        return []
    allp = np.concatenate(pts)
    limit = 0.3 * float(np.ptp(allp[:, 1]) or 1.0)
    out = []
    for s in segments:
        if s.skin_joints is not None or not len(s.positions):
            continue
        lo, hi = s.positions.min(axis=0), s.positions.max(axis=0)
        center = joints[s.joint].center
        gap = float(np.linalg.norm(np.maximum(0, np.maximum(lo - center, center - hi))))
        if gap > limit:
            out.append(
                f"segment {s.name!r} lies {gap:.3f} units from its joint "
                f"{joints[s.joint].name!r} (kept where the file puts it)"
            )
    return out


def _declared(scene: Scene) -> dict[str, list[Node]]:
    """Every distinct Joint and Segment node in the file, inside the humanoid or not."""
    out: dict[str, list[Node]] = {"Joint": [], "Segment": []}
    for node in scene.walk():
        if node.type in JOINT:
            out["Joint"].append(node)
        elif node.type in SEGMENT:
            out["Segment"].append(node)
    return out


def _humanoid_name(humanoid: Node | None, scene: Scene) -> str:
    if humanoid is not None:
        for info in _get(humanoid, "info", []) or []:
            key, _, value = str(info).partition("=")
            # "Nancy V1.2b" names a body; a bare "2.0" (BoxMan) is only a spec version
            if key.strip() == "humanoidVersion" and re.search(r"[A-Za-z]", value):
                return value.strip()
    stem = scene.file.replace("\\", "/").rsplit("/", 1)[-1]
    return stem.split(".")[0] or "humanoid"
