"""The walk over the skeleton: joints with their rest centres, segments with their geometry
flattened into the body frame, sites; every other node is walked as a viewer would."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from snhc.content import geometry
from snhc.content.diagnostics import Diagnostic
from snhc.content.errors import ParseError
from snhc.content.hanim import shapes
from snhc.content.hanim.naming import Namer, site_name
from snhc.content.hanim.nodes import (
    GROUPS,
    JOINT,
    SEGMENT,
    SITE,
    finite,
    get,
    label,
    transform_matrix,
)
from snhc.content.vrml.scene import Node

# USE inside USE can make a small file describe an exponential tree (DEF G2 Group { children
# [USE G1 USE G1] } ...): the walk stops there, before it copies what a limit would refuse.
# Real models: under 200 nodes, 100 shapes, 25 000 vertices and 42 000 triangles, and nodes
# nested 26 deep.
MAX_VISITS = 1_000_000
MAX_SHAPES = 20_000
MAX_DEPTH = 256  # nodes nested in the walk (a chain of USEs can nest deeper than the text)
MAX_VERTICES = 1_000_000
MAX_TRIANGLES = 2_000_000
MAX_OUTPUT_BYTES = 256 << 20  # the body.bdp text, estimated as below
# body.bdp bytes per vertex (a position and a normal row) and per triangle (an index and a
# face-normal row): floats are written as repr(float32 value), about 19 characters each.
BDP_VERTEX_BYTES = 120
BDP_TRIANGLE_BYTES = 80


@dataclass
class Site:
    """An H-Anim Site: a named landmark (end effector, viewpoint mount) on a joint."""

    name: str  # the standard site name when it resolves, else as written
    joint: int  # index of the enclosing joint (-1 outside the skeleton)
    position: np.ndarray  # (3,) the site's origin in the body frame


@dataclass
class Piece:
    """One Shape's mesh in the body frame."""

    mesh: geometry.Mesh
    material: int
    skin_coord: Node | None = None  # the Coordinate node the mesh indexes, for skinning


@dataclass
class SegmentRec:
    name: str
    joint: int
    pieces: list[Piece] = field(default_factory=list)


@dataclass
class JointRec:
    node: Node
    name: str
    parent: int
    center: np.ndarray
    source_name: str = ""


class Walker:
    """Collects joints, segments, sites and materials from the nodes it is shown."""

    def __init__(self, diagnostics: list[Diagnostic]) -> None:
        self.diagnostics = diagnostics
        self.namer = Namer(diagnostics)
        self.joints: list[JointRec] = []
        self.segments: list[SegmentRec] = []
        self.loose: dict[int, SegmentRec] = {}  # geometry directly under a joint
        self.materials = shapes.Materials()
        self.sites: list[Site] = []
        self.shapes = 0
        self.visits = 0
        self.depth = 0
        self.vertices = 0  # placed so far, every USE copy counted
        self.triangles = 0
        self.work = geometry.Work()  # the file's ear-clipping budget
        self._meshes: dict[int, tuple[geometry.Mesh | None, Node | None]] = {}
        self.two_sided = 0
        self.skipped: dict[str, int] = {}
        self.missing: list[str] = []  # the first URL of each Inline whose file was not loaded
        self._seen_joints: set[int] = set()
        self.found: set[int] = set()  # ids of the Joint and Segment nodes used

    @property
    def mapped(self) -> dict[str, str]:
        return self.namer.mapped

    def warn(self, code: str, message: str, *, once: bool = False) -> None:
        """A warning about the humanoid (`once`: not repeated when it is there already)."""
        found = Diagnostic(code, message)
        if not (once and found in self.diagnostics):
            self.diagnostics.append(found)

    # joints, segments, sites ------------------------------------------------------------------
    def joint(self, node: Node, m: np.ndarray, parent: int) -> None:
        if id(node) in self._seen_joints:
            self.warn("hanim/joint-reused", f"joint {label(node)} is USEd twice; the second "
                      "copy ignored")
            return
        self._seen_joints.add(id(node))
        self.found.add(id(node))
        t = np.asarray(get(node, "translation", (0, 0, 0)), float)
        c = np.asarray(get(node, "center", (0, 0, 0)), float)
        center = finite((m @ np.r_[t + c, 1.0])[:3], node)
        index = len(self.joints)
        name, source = self.namer.joint(node, index)
        self.joints.append(JointRec(node, name, parent, center, source))
        m_joint = m @ transform_matrix(node)
        for child in get(node, "children", []):
            self.visit(child, m_joint, index, None)

    def segment(self, node: Node, m: np.ndarray, joint: int) -> None:
        self.found.add(id(node))
        owner = self.joints[joint].name if joint >= 0 else None
        rec = SegmentRec(self.namer.segment(node, owner, len(self.segments)), joint)
        self.segments.append(rec)
        for child in get(node, "children", []):
            self.visit(child, m, joint, rec)

    # generic nodes ----------------------------------------------------------------------------
    def visit(self, node: Node | None, m: np.ndarray, joint: int, seg: SegmentRec | None):
        if node is None:
            return
        self.visits += 1
        if self.visits > MAX_VISITS:
            raise ParseError(f"the humanoid expands to more than {MAX_VISITS:,} nodes through "
                             "USE (MAX_VISITS)", *node.loc)
        if self.depth >= MAX_DEPTH:
            raise ParseError(f"nodes nested deeper than {MAX_DEPTH} through USE (MAX_DEPTH)",
                             *node.loc)
        self.depth += 1
        try:
            self._visit(node, m, joint, seg)
        finally:
            self.depth -= 1

    def _visit(self, node: Node, m: np.ndarray, joint: int, seg: SegmentRec | None) -> None:
        kind = node.type
        if kind in JOINT:
            self.joint(node, m, joint)
        elif kind in SEGMENT:
            if seg is not None:
                self.warn("hanim/nested-segment", f"segment {label(node)} nested in a segment")
            self.segment(node, m, joint)
        elif kind in SITE:
            m_site = finite(m @ transform_matrix(node), node)
            self.sites.append(Site(site_name(node), joint, m_site[:3, 3].copy()))
            self._children(get(node, "children", []), m_site, joint, seg)
        elif kind == "Transform":
            if get(node, "visible", True):
                self._children(get(node, "children", []), m @ transform_matrix(node), joint, seg)
        elif kind in GROUPS:
            if get(node, "visible", True):
                self._children(get(node, "children", []), m, joint, seg)
        elif kind == "LOD":  # the most detailed level is what a close viewer shows
            levels = get(node, "level", []) or get(node, "children", [])
            self.visit(levels[0] if levels else None, m, joint, seg)
        elif kind == "Switch":
            choices = get(node, "choice", []) or get(node, "children", [])
            which = int(get(node, "whichChoice", -1))
            self.visit(choices[which] if 0 <= which < len(choices) else None, m, joint, seg)
        elif kind == "Inline":
            if node.body:
                self._children(node.body, m, joint, seg)
            else:  # the parser has already warned about the missing file, where it was named
                self.skipped["Inline"] = self.skipped.get("Inline", 0) + 1
                urls = get(node, "url", [])
                self.missing.append(str(urls[0]) if isinstance(urls, list) and urls else "")
        elif kind == "Shape":
            self.shape(node, m, joint, seg)
        elif node.proto is not None and node.body:  # any other PROTO: its first body node
            self.visit(node.body[0], m, joint, seg)

    def _children(self, nodes, m, joint, seg) -> None:
        for child in nodes or []:
            self.visit(child, m, joint, seg)

    # geometry ---------------------------------------------------------------------------------
    def shape(self, node: Node, m: np.ndarray, joint: int, seg: SegmentRec | None) -> None:
        geom = get(node, "geometry", None)
        if geom is None:
            return
        if seg is None:
            if joint < 0:
                self.warn("hanim/loose-geometry",
                          "geometry outside every joint is bound to the root joint", once=True)
            seg = self._loose(max(joint, 0))
        if id(geom) not in self._meshes:  # a USEd geometry is triangulated once
            self._meshes[id(geom)] = shapes.mesh(geom, seg.name, self.diagnostics, self.skipped,
                                                 self.work)
        mesh, coord = self._meshes[id(geom)]
        if mesh is None:
            return
        if geom.type == "IndexedFaceSet" and not get(geom, "solid", True):
            self.two_sided += 1  # the renderer draws both faces (no culling): nothing to add
        self.shapes += 1
        if self.shapes > MAX_SHAPES:
            raise ParseError(f"the humanoid has more than {MAX_SHAPES:,} shapes (MAX_SHAPES)",
                             *node.loc)
        self._charge(mesh, node)
        finite(m, node)
        placed = mesh.transformed(m)
        finite(placed.positions, node)
        seg.pieces.append(Piece(placed, self.materials.index(node), coord))

    def _charge(self, mesh: geometry.Mesh, node: Node) -> None:
        """Count a copy of `mesh` against the body limits before it is made."""
        self.vertices += mesh.num_vertices
        self.triangles += mesh.num_triangles
        size = self.vertices * BDP_VERTEX_BYTES + self.triangles * BDP_TRIANGLE_BYTES
        for count, limit, what, name in (
            (self.vertices, MAX_VERTICES, "vertices", "MAX_VERTICES"),
            (self.triangles, MAX_TRIANGLES, "triangles", "MAX_TRIANGLES"),
            (size, MAX_OUTPUT_BYTES, "bytes of body.bdp", "MAX_OUTPUT_BYTES"),
        ):
            if count > limit:
                raise ParseError(f"the humanoid's shapes, every USE copy counted, come to more "
                                 f"than {limit:,} {what} ({name})", *node.loc)

    def _loose(self, joint: int) -> SegmentRec:
        if joint not in self.loose:
            name = f"{self.joints[joint].name}_geometry" if self.joints else "geometry"
            self.loose[joint] = SegmentRec(name, joint)
            self.warn("hanim/loose-geometry",
                      f"geometry directly under joint outside a Segment → {name!r}")
        return self.loose[joint]
