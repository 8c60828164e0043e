"""Triangle meshes from VRML geometry: IndexedFaceSet polygons and the four primitives.

Normals follow the paper's rule: a face normal is the cross product of two edge vectors of
the triangle, and a vertex normal is the plain average of the unit normals of the faces that
share the vertex. VRML's `creaseAngle` limits that average to faces whose normals are less
than the crease angle apart from the face in question, so sharp edges stay sharp; the vertex
is split wherever its corners end up with different normals.

Everything here works in the node's local frame; `Mesh.transformed` takes it to the body frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Corner normals closer than this (per component) share one vertex.
_NORMAL_QUANTUM = 1e-4
# Limits that keep hostile input from taking hours or all memory (real models: polygons of at
# most 5 vertices, at most 28 faces at a vertex).
MAX_EAR_CLIP = 256  # polygon vertices; larger polygons are fanned
MAX_SMOOTH_FACES = 256  # faces at one vertex for crease-angle smoothing; beyond: flat
# Ear clipping costs about n (n + 64) units (~1 us each) for a polygon of n corners: n clips,
# each a few numpy calls over up to n points. The units of one file's polygons of 5 or more
# corners are charged before any is clipped (5 000 spirals of 256 corners would take minutes).
# Real models: polygons of at most 5 corners (Nancy, the most: 690 units).
MAX_EAR_CLIP_WORK = 10_000_000
_PAIRS_PER_CHUNK = 1 << 22


class WorkLimit(Exception):
    """A file's polygons need more ear-clipping work than its `Work` allows."""


class Work:
    """The ear-clipping units left to one file (shared by every IndexedFaceSet in it)."""

    def __init__(self, limit: int | None = None) -> None:
        self.limit = MAX_EAR_CLIP_WORK if limit is None else limit
        self.spent = 0

    def spend(self, units: int) -> None:
        self.spent += units
        if self.spent > self.limit:
            raise WorkLimit(f"triangulating the polygons takes {self.spent:,} ear-clipping "
                            f"units, over the file's {self.limit:,} (MAX_EAR_CLIP_WORK)")


@dataclass
class Mesh:
    positions: np.ndarray  # (V, 3) float64
    normals: np.ndarray  # (V, 3) float64, unit
    triangles: np.ndarray  # (T, 3) int64, counter-clockwise seen from outside
    face_normals: np.ndarray  # (T, 3) float64, unit
    source: np.ndarray  # (V,) int64: index of the source coordinate, -1 for primitives

    @property
    def num_vertices(self) -> int:
        return len(self.positions)

    @property
    def num_triangles(self) -> int:
        return len(self.triangles)

    def transformed(self, matrix: np.ndarray) -> Mesh:
        """This mesh under a 4x4 affine transform (normals by the inverse transpose)."""
        lin, shift = matrix[:3, :3], matrix[:3, 3]
        normal_m = np.linalg.pinv(lin).T  # pinv: a flattening scale must not crash
        tris = self.triangles
        if np.linalg.det(lin) < 0:  # a mirror turns the winding inside out
            tris = tris[:, ::-1].copy()
        return Mesh(
            self.positions @ lin.T + shift,
            unit(self.normals @ normal_m.T),
            tris,
            unit(self.face_normals @ normal_m.T),
            self.source,
        )

    def flipped(self) -> Mesh:
        """The back side: reversed winding and negated normals."""
        return Mesh(
            self.positions,
            -self.normals,
            self.triangles[:, ::-1].copy(),
            -self.face_normals,
            self.source,
        )


def empty_mesh() -> Mesh:
    return Mesh(
        np.zeros((0, 3)),
        np.zeros((0, 3)),
        np.zeros((0, 3), np.int64),
        np.zeros((0, 3)),
        np.zeros(0, np.int64),
    )


def concat(meshes: list[Mesh]) -> Mesh:
    """One mesh holding all of `meshes` (triangle indices shifted)."""
    meshes = [m for m in meshes if m.num_vertices]
    if not meshes:
        return empty_mesh()
    offsets = np.cumsum([0] + [m.num_vertices for m in meshes[:-1]])
    return Mesh(
        np.concatenate([m.positions for m in meshes]),
        np.concatenate([m.normals for m in meshes]),
        np.concatenate([m.triangles + o for m, o in zip(meshes, offsets, strict=True)]),
        np.concatenate([m.face_normals for m in meshes]),
        np.concatenate([m.source for m in meshes]),
    )


def unit(v: np.ndarray) -> np.ndarray:
    """`v` scaled to length 1 along its last axis (a zero vector stays zero)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v, dtype=np.float64), where=n > 1e-30)


def smooth_mesh(positions: np.ndarray, triangles: np.ndarray) -> Mesh:
    """A mesh of shared vertices, as authoring tools build closed smooth surfaces: face
    normals from two edge vectors, each vertex normal the plain average of its faces' unit
    normals (the paper's rule with no crease), vertices kept in the given order."""
    positions = np.asarray(positions, np.float64).reshape(-1, 3)
    triangles = np.asarray(triangles, np.int64).reshape(-1, 3)
    fn = face_normals(positions, triangles)
    acc = np.zeros_like(positions)
    for k in range(3):
        np.add.at(acc, triangles[:, k], fn)
    return Mesh(positions, unit(acc), triangles, fn, np.arange(len(positions), dtype=np.int64))


def face_normals(positions: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Unit normal of each triangle from its two edge vectors (zero for a degenerate one)."""
    p0, p1, p2 = (positions[triangles[:, k]] for k in range(3))
    return unit(np.cross(p1 - p0, p2 - p0))


# --- polygon triangulation -------------------------------------------------------------------


def _newell_normal(pts: np.ndarray) -> np.ndarray:
    """The polygon's normal by Newell's method: robust for concave and slightly warped faces."""
    nxt = np.roll(pts, -1, axis=0)
    return np.array(
        [
            np.sum((pts[:, 1] - nxt[:, 1]) * (pts[:, 2] + nxt[:, 2])),
            np.sum((pts[:, 2] - nxt[:, 2]) * (pts[:, 0] + nxt[:, 0])),
            np.sum((pts[:, 0] - nxt[:, 0]) * (pts[:, 1] + nxt[:, 1])),
        ]
    )


def _project_2d(pts: np.ndarray) -> np.ndarray:
    """The polygon in its own plane, oriented so that it winds counter-clockwise."""
    n = _newell_normal(pts)
    length = np.linalg.norm(n)
    if length < 1e-30:
        return pts[:, :2].copy()
    n = n / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(helper, n)
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    return np.stack([pts @ u, pts @ v], axis=1)


def _cross2(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


def _any_inside(q: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> bool:
    """Whether any of the points q (k, 2) lies inside or on the triangle a b c (ccw)."""
    qx, qy = q[:, 0], q[:, 1]
    inside = (b[0] - a[0]) * (qy - a[1]) - (b[1] - a[1]) * (qx - a[0]) >= 0
    inside &= (c[0] - b[0]) * (qy - b[1]) - (c[1] - b[1]) * (qx - b[0]) >= 0
    inside &= (a[0] - c[0]) * (qy - c[1]) - (a[1] - c[1]) * (qx - c[0]) >= 0
    return bool(inside.any())


def triangulate_polygon(points: np.ndarray) -> np.ndarray:
    """Ear-clip one planar polygon (convex or concave) given as (n, 3) points in order.

    Returns (n - 2, 3) indices into `points`, wound like the polygon itself.
    """
    n = len(points)
    if n == 3:
        return np.array([[0, 1, 2]], np.int64)
    p2 = _project_2d(np.asarray(points, np.float64))
    scale = max(float(np.ptp(p2, axis=0).max()), 1e-30)
    eps = 1e-12 * scale * scale
    remaining = list(range(n))
    out: list[tuple[int, int, int]] = []
    while len(remaining) > 3:
        m = len(remaining)
        left = p2[remaining]
        for k in range(m):
            i, j, c = remaining[k - 1], remaining[k], remaining[(k + 1) % m]
            if _cross2(p2[i], p2[j], p2[c]) <= eps:
                continue  # reflex or flat corner: not an ear
            others = np.delete(left, [k - 1 if k else m - 1, k, (k + 1) % m], axis=0)
            if _any_inside(others, p2[i], p2[j], p2[c]):
                continue
            out.append((i, j, c))
            del remaining[k]
            break
        else:  # degenerate (collinear or self-touching) leftovers: fan what remains
            out.extend((remaining[0], remaining[t], remaining[t + 1]) for t in range(1, m - 1))
            remaining = []
    if len(remaining) == 3:
        out.append((remaining[0], remaining[1], remaining[2]))
    return np.array(out, np.int64).reshape(-1, 3)


# --- vertex normals with a crease angle ------------------------------------------------------


def corner_normals(
    corner_vertex: np.ndarray,
    corner_face: np.ndarray,
    fnormals: np.ndarray,
    crease_angle: float,
    warnings: list[str] | None = None,
) -> np.ndarray:
    """Normal of each corner: the plain average of the unit normals of the faces that share
    its vertex and lie within `crease_angle` of the corner's own face (always included).

    `corner_vertex` and `corner_face` are parallel (C,) arrays; `fnormals` is (F, 3). A face
    that touches a vertex with several corners (a triangulated polygon) counts once. The
    comparison costs valence² per vertex: a vertex shared by more than MAX_SMOOTH_FACES
    faces (no real model comes near) is shaded flat instead, with a warning.
    """
    if len(corner_vertex) == 0:
        return np.zeros((0, 3))
    keys = corner_vertex.astype(np.int64) * len(fnormals) + corner_face
    uniq, back = np.unique(keys, return_inverse=True)
    vert, face = uniq // len(fnormals), uniq % len(fnormals)
    num = len(uniq)  # sorted by vertex, so each vertex's corners are contiguous
    starts = np.flatnonzero(np.r_[True, vert[1:] != vert[:-1]])
    sizes = np.diff(np.r_[starts, num])
    group = np.repeat(np.arange(len(starts)), sizes)
    crowded = sizes > MAX_SMOOTH_FACES
    if crowded.any() and warnings is not None:
        warnings.append(f"{int(crowded.sum())} vertex(es) shared by more than "
                        f"{MAX_SMOOTH_FACES} faces shaded flat")
    flat = crowded[group]
    rep = np.where(flat, 1, sizes[group])  # pairs (corner, other corner of its vertex)
    cos_limit = math.cos(min(max(crease_angle, 0.0), math.pi))
    acc = np.zeros((num, 3))
    # Whole corners in chunks of about _PAIRS_PER_CHUNK pairs: memory stays bounded.
    cuts = np.searchsorted(np.cumsum(rep), np.arange(_PAIRS_PER_CHUNK, rep.sum(), _PAIRS_PER_CHUNK))
    for lo, hi in zip(np.r_[0, cuts], np.r_[cuts, num], strict=True):
        r = rep[lo:hi]
        first = np.repeat(np.arange(lo, hi), r)
        offset = np.arange(len(first)) - np.repeat(np.cumsum(r) - r, r)
        second = np.where(flat[first], first, starts[group[first]] + offset)
        dots = np.einsum("ij,ij->i", fnormals[face[first]], fnormals[face[second]])
        keep = (dots >= cos_limit - 1e-9) | (first == second)
        np.add.at(acc, first[keep], fnormals[face[second[keep]]])
    return unit(acc)[back.reshape(-1)]


def weld(
    positions: np.ndarray,
    source: np.ndarray,
    corner_vertex: np.ndarray,
    corner_normal: np.ndarray,
    fnormals: np.ndarray,
) -> Mesh:
    """Build the mesh: one vertex per distinct (source vertex, corner normal) pair."""
    if len(corner_vertex) == 0:
        return empty_mesh()
    quant = np.round(corner_normal / _NORMAL_QUANTUM).astype(np.int64)
    keys = np.concatenate([corner_vertex[:, None], quant], axis=1)
    uniq, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    vid = uniq[:, 0]
    return Mesh(
        positions[vid].astype(np.float64),
        unit(corner_normal[first]),
        inverse.reshape(-1, 3).astype(np.int64),
        fnormals,
        source[vid].astype(np.int64),
    )


# --- IndexedFaceSet --------------------------------------------------------------------------


def _split_faces(index: np.ndarray) -> list[np.ndarray]:
    """coordIndex-style list → one array per face (-1 separates; a trailing -1 is optional)."""
    index = np.asarray(index, np.int64).reshape(-1)
    cuts = np.flatnonzero(index < 0)
    bounds = np.r_[-1, cuts, len(index)]
    return [index[a + 1 : b] for a, b in zip(bounds[:-1], bounds[1:], strict=True) if b - a > 1]


def _normal_indices(
    faces: list[np.ndarray],
    num_normals: int,
    normal_index: np.ndarray | None,
    per_vertex: bool,
    warn: list[str],
) -> list[np.ndarray] | None:
    """Index into the explicit normals for every corner of every face, as VRML defines it."""
    given = normal_index if normal_index is not None and len(normal_index) > 0 else None
    if per_vertex:
        out = _split_faces(given) if given is not None else faces
    else:
        per_face = np.asarray(given, np.int64) if given is not None else np.arange(len(faces))
        if len(per_face) < len(faces):
            out = None
        else:
            out = [np.full(len(f), per_face[k]) for k, f in enumerate(faces)]
    if out is None or len(out) != len(faces):
        warn.append("normalIndex does not match coordIndex; normals recomputed")
        return None
    for f, n in zip(faces, out, strict=True):
        if len(n) != len(f) or (len(n) and (n.max() >= num_normals or n.min() < 0)):
            warn.append("normal indices out of range; normals recomputed")
            return None
    return out


def _valid_faces(faces: list[np.ndarray], num_coords: int) -> list[int]:
    """Indices of the faces with at least 3 corners, all naming an existing coordinate."""
    if not faces:
        return []
    lengths = np.array([len(f) for f in faces])
    flat = np.concatenate(faces)
    starts = np.r_[0, np.cumsum(lengths)[:-1]]
    good = (
        (lengths >= 3)
        & (np.minimum.reduceat(flat, starts) >= 0)
        & (np.maximum.reduceat(flat, starts) < num_coords)
    )
    return np.flatnonzero(good).tolist()


def polygon_normals(coords: np.ndarray, faces: list[np.ndarray]) -> np.ndarray:
    """Unit normal of each polygon. For a triangle it is the cross product of two edge
    vectors; for a larger polygon the Newell sum, which is the same for a planar convex face
    and stays right for a concave one (where two edges at a reflex corner would point in)."""
    lengths = np.array([len(f) for f in faces])
    flat = np.concatenate(faces)
    starts = np.r_[0, np.cumsum(lengths)[:-1]]
    nxt = np.arange(len(flat)) + 1
    nxt[starts + lengths - 1] = starts  # close every polygon
    p = coords[flat] - np.repeat(coords[flat[starts]], lengths, axis=0)  # about corner 0
    return unit(np.add.reduceat(np.cross(p, p[nxt]), starts, axis=0))


def _triangulate_faces(
    coords: np.ndarray, faces: list[np.ndarray], warn: list[str], work: Work | None
) -> tuple[np.ndarray, ...]:
    """Face-local corner numbers (T, 3) of every triangle, and the face (T,) it came from."""
    lengths = np.array([len(f) for f in faces])
    if work is not None:  # quads cost a constant each: only larger polygons are charged
        clipped = lengths[(lengths > 4) & (lengths <= MAX_EAR_CLIP)].astype(np.int64)
        work.spend(int(np.sum(clipped * (clipped + 64))))
    tri = np.flatnonzero(lengths == 3)  # the common case, in bulk
    corners, owner = [np.tile(_TRIANGLE, (len(tri), 1))], [tri]
    huge = 0
    for f in np.flatnonzero(lengths > 3):
        if lengths[f] > MAX_EAR_CLIP:  # ear clipping costs n² or more: fan it
            n = int(lengths[f])
            local = np.c_[np.zeros(n - 2, np.int64), np.arange(1, n - 1), np.arange(2, n)]
            huge += 1
        else:
            local = triangulate_polygon(coords[faces[f]])
        corners.append(local)
        owner.append(np.full(len(local), f))
    if huge:
        warn.append(f"{huge} polygon(s) of more than {MAX_EAR_CLIP} vertices fanned "
                    "from their first vertex (taken as convex)")
    local, tri_face = np.concatenate(corners), np.concatenate(owner)
    order = np.argsort(tri_face, kind="stable")  # keep the file's face order
    return local[order], tri_face[order]


_TRIANGLE = np.array([[0, 1, 2]], np.int64)


def indexed_face_set(
    coords: np.ndarray,
    coord_index: np.ndarray,
    *,
    ccw: bool = True,
    crease_angle: float = 0.0,
    normals: np.ndarray | None = None,
    normal_index: np.ndarray | None = None,
    normal_per_vertex: bool = True,
    warnings: list[str] | None = None,
    work: Work | None = None,
) -> Mesh:
    """Triangulate an IndexedFaceSet (polygons of any size, concave ones too).

    With explicit `normals` the author's normals are kept (per vertex or per face, through
    `normal_index` as VRML defines it); otherwise they come from `crease_angle`. `ccw=False`
    faces are re-wound so every output triangle is counter-clockwise seen from outside.
    Ear clipping is charged to `work`, the file's budget, before it starts (WorkLimit).
    """
    warn = warnings if warnings is not None else []
    coords = np.asarray(coords, np.float64).reshape(-1, 3)
    faces = _split_faces(coord_index)
    nidx = None
    if normals is not None and len(normals):
        normals = np.asarray(normals, np.float64).reshape(-1, 3)
        nidx = _normal_indices(faces, len(normals), normal_index, normal_per_vertex, warn)
    ok = _valid_faces(faces, len(coords))
    if len(ok) < len(faces):
        warn.append(
            f"{len(faces) - len(ok)} face(s) with fewer than 3 vertices or bad indices skipped"
        )
    faces = [faces[k][:: 1 if ccw else -1] for k in ok]
    if nidx is not None:
        nidx = [nidx[k][:: 1 if ccw else -1] for k in ok]
    if not faces:
        return empty_mesh()
    pnormals = polygon_normals(coords, faces)
    keep = np.flatnonzero(np.any(pnormals != 0, axis=1))
    if len(keep) < len(faces):
        warn.append(f"{len(faces) - len(keep)} degenerate (zero-area) face(s) dropped")
        faces, pnormals = [faces[k] for k in keep], pnormals[keep]
        nidx = [nidx[k] for k in keep] if nidx is not None else None
    if not faces:
        return empty_mesh()
    local, tri_face = _triangulate_faces(coords, faces, warn, work)
    offsets = np.r_[0, np.cumsum([len(f) for f in faces])[:-1]]
    corner = (local + offsets[tri_face][:, None]).reshape(-1)  # index into the flat corners
    tris = np.concatenate(faces)[corner].reshape(-1, 3)
    fn = face_normals(coords, tris)
    good = np.linalg.norm(fn, axis=1) > 0.5  # slivers an ear clip can leave on a flat run
    tris, fn, corner, tri_face = tris[good], fn[good], corner.reshape(-1, 3)[good], tri_face[good]
    if nidx is not None and normals is not None:
        cn = unit(normals[np.concatenate(nidx)[corner.reshape(-1)]])
    else:
        cn = corner_normals(tris.reshape(-1), np.repeat(tri_face, 3), pnormals, crease_angle,
                            warn)
    return weld(coords, np.arange(len(coords)), tris.reshape(-1), cn, fn)


# --- primitives ------------------------------------------------------------------------------


def _from_grid(positions: np.ndarray, normals: np.ndarray, tris: np.ndarray) -> Mesh:
    tris = np.asarray(tris, np.int64).reshape(-1, 3)
    fn = face_normals(positions, tris)
    keep = np.linalg.norm(fn, axis=1) > 0.5  # pole triangles of a sphere collapse
    return Mesh(
        positions.astype(np.float64),
        unit(normals.astype(np.float64)),
        tris[keep],
        fn[keep],
        np.full(len(positions), -1, np.int64),
    )


def box(size: tuple[float, float, float] = (2.0, 2.0, 2.0)) -> Mesh:
    """A VRML Box centred on the origin: 6 flat faces, 24 vertices, 12 triangles."""
    half = np.asarray(size, np.float64) / 2
    pos: list[np.ndarray] = []
    nrm: list[np.ndarray] = []
    tris: list[tuple[int, int, int]] = []
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = np.zeros(3)
            n[axis] = sign
            u = np.zeros(3)
            u[(axis + 1) % 3] = 1.0
            v = np.cross(n, u)
            base = len(pos)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                pos.append((n + a * u + b * v) * half)
                nrm.append(n)
            tris += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    return _from_grid(np.array(pos), np.array(nrm), np.array(tris))


def sphere(radius: float = 1.0, stacks: int = 12, slices: int = 24) -> Mesh:
    """A VRML Sphere as a latitude/longitude grid with exact normals."""
    theta = np.linspace(0.0, math.pi, stacks + 1)  # from +Y down to -Y
    phi = np.linspace(0.0, 2 * math.pi, slices + 1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    n = np.stack([np.sin(t) * np.sin(p), np.cos(t), np.sin(t) * np.cos(p)], axis=-1)
    n = n.reshape(-1, 3)
    w = slices + 1
    i, j = np.meshgrid(np.arange(stacks), np.arange(slices), indexing="ij")
    a, b = (i * w + j).ravel(), ((i + 1) * w + j).ravel()
    tris = np.stack([np.stack([a, b, b + 1], 1), np.stack([a, b + 1, a + 1], 1)], 1)
    return _from_grid(n * radius, n, tris.reshape(-1, 3))


def _disc(y: float, radius: float, up: bool, slices: int) -> tuple[np.ndarray, ...]:
    ang = np.linspace(0.0, 2 * math.pi, slices, endpoint=False)
    rim = np.stack([radius * np.sin(ang), np.full(slices, y), radius * np.cos(ang)], axis=1)
    pos = np.vstack([[0.0, y, 0.0], rim])
    nrm = np.tile([0.0, 1.0 if up else -1.0, 0.0], (slices + 1, 1))
    k = np.arange(slices)
    a, b = 1 + k, 1 + (k + 1) % slices
    tris = np.stack([np.zeros(slices, np.int64), a, b] if up else [np.zeros(slices), b, a], 1)
    return pos, nrm, tris.astype(np.int64)


def _side(r_bottom: float, r_top: float, height: float, slices: int) -> tuple[np.ndarray, ...]:
    ang = np.linspace(0.0, 2 * math.pi, slices + 1)
    sx, sz = np.sin(ang), np.cos(ang)
    h = height / 2
    bottom = np.stack([r_bottom * sx, np.full_like(sx, -h), r_bottom * sz], 1)
    top = np.stack([r_top * sx, np.full_like(sx, h), r_top * sz], 1)
    slope = (r_bottom - r_top) / height if height else 0.0
    nrm = np.stack([sx, np.full_like(sx, slope), sz], 1)
    pos = np.vstack([bottom, top])
    w = slices + 1
    k = np.arange(slices)
    tris = np.concatenate([np.stack([k, k + 1, w + k + 1], 1), np.stack([k, w + k + 1, w + k], 1)])
    return pos, np.vstack([nrm, nrm]), tris


def _assemble(parts: list[tuple[np.ndarray, ...]]) -> Mesh:
    return concat([_from_grid(*p) for p in parts])


def cylinder(
    radius: float = 1.0,
    height: float = 2.0,
    side: bool = True,
    top: bool = True,
    bottom: bool = True,
    slices: int = 24,
) -> Mesh:
    """A VRML Cylinder along Y, centred on the origin."""
    parts = []
    if side:
        parts.append(_side(radius, radius, height, slices))
    if top:
        parts.append(_disc(height / 2, radius, True, slices))
    if bottom:
        parts.append(_disc(-height / 2, radius, False, slices))
    return _assemble(parts)


def cone(
    bottom_radius: float = 1.0,
    height: float = 2.0,
    side: bool = True,
    bottom: bool = True,
    slices: int = 24,
) -> Mesh:
    """A VRML Cone along Y with its apex at +height/2."""
    parts = []
    if side:
        parts.append(_side(bottom_radius, 0.0, height, slices))
    if bottom:
        parts.append(_disc(-height / 2, bottom_radius, False, slices))
    return _assemble(parts)
