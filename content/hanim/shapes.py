"""A Shape's geometry as a triangle mesh in its local frame, and its material."""

from __future__ import annotations

from snhc.content import geometry
from snhc.content.diagnostics import Diagnostic
from snhc.content.errors import ParseError
from snhc.content.hanim.nodes import PRIMITIVES, get
from snhc.content.model import Material
from snhc.content.vrml.scene import Node


def mesh(geom: Node, where: str, warnings: list[Diagnostic], skipped: dict[str, int],
         work: geometry.Work | None = None) -> tuple[geometry.Mesh | None, Node | None]:
    """The mesh of a geometry node and the Coordinate node it indexes (for skinning).

    `where` names the segment in warnings; unsupported geometry is counted in `skipped`;
    ear clipping is charged to `work`, the file's budget (a ParseError here past it).
    """
    kind = geom.type
    if kind == "IndexedFaceSet":
        coord = get(geom, "coord", None)
        points = get(coord, "point", None) if coord is not None else None
        if points is None or len(points) == 0:
            return None, None
        normal = get(geom, "normal", None)
        vectors = get(normal, "vector", None) if normal is not None else None
        found: list[Diagnostic] = []
        try:
            result = geometry.indexed_face_set(
                points,
                get(geom, "coordIndex", []),
                ccw=bool(get(geom, "ccw", True)),
                crease_angle=float(get(geom, "creaseAngle", 0.0)),
                normals=vectors,
                normal_index=get(geom, "normalIndex", None),
                normal_per_vertex=bool(get(geom, "normalPerVertex", True)),
                warnings=found,
                work=work,
            )
        except geometry.WorkLimit as exc:
            raise ParseError(f"IndexedFaceSet: {exc}", *geom.loc) from None
        warnings += [w.prefixed(f"segment {where!r}: ") for w in found]
        return result, coord
    if kind in PRIMITIVES:
        return primitive(geom), None
    skipped[kind] = skipped.get(kind, 0) + 1
    message = Diagnostic("hanim/unsupported-geometry", f"{kind} geometry is not supported; skipped")
    if message not in warnings:
        warnings.append(message)
    return None, None


def primitive(geom: Node) -> geometry.Mesh:
    """A Box, Sphere, Cylinder or Cone."""
    kind = geom.type
    if kind == "Box":
        return geometry.box(tuple(get(geom, "size", (2, 2, 2))))
    if kind == "Sphere":
        return geometry.sphere(float(get(geom, "radius", 1.0)))
    if kind == "Cylinder":
        return geometry.cylinder(
            float(get(geom, "radius", 1.0)),
            float(get(geom, "height", 2.0)),
            side=bool(get(geom, "side", True)),
            top=bool(get(geom, "top", True)),
            bottom=bool(get(geom, "bottom", True)),
        )
    return geometry.cone(
        float(get(geom, "bottomRadius", 1.0)),
        float(get(geom, "height", 2.0)),
        side=bool(get(geom, "side", True)),
        bottom=bool(get(geom, "bottom", True)),
    )


class Materials:
    """The body's material table: one entry per distinct material, in order of first use."""

    def __init__(self) -> None:
        self.table: list[Material] = []
        self._keys: dict[tuple, int] = {}

    def index(self, shape: Node) -> int:
        """Index of the Shape's material (a default grey when it has none)."""
        appearance = get(shape, "appearance", None)
        mat = get(appearance, "material", None) if appearance is not None else None
        if mat is None:
            value = Material(name="default")
        else:
            value = Material(
                name=mat.def_name or "",
                diffuse=_color(get(mat, "diffuseColor", (0.8, 0.8, 0.8))),
                specular=_color(get(mat, "specularColor", (0, 0, 0))),
                emissive=_color(get(mat, "emissiveColor", (0, 0, 0))),
                ambient_intensity=float(get(mat, "ambientIntensity", 0.2)),
                shininess=float(get(mat, "shininess", 0.2)),
                transparency=float(get(mat, "transparency", 0.0)),
            )
        key = (
            value.diffuse,
            value.specular,
            value.emissive,
            value.ambient_intensity,
            value.shininess,
            value.transparency,
        )
        if key not in self._keys:
            value.name = value.name or f"material{len(self.table)}"
            self._keys[key] = len(self.table)
            self.table.append(value)
        return self._keys[key]


def _color(value) -> tuple[float, float, float]:
    r, g, b = (float(v) for v in value)
    return (r, g, b)
