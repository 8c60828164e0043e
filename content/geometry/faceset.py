"""IndexedFaceSet → Mesh: faces, their corners' normals (given or computed), triangles."""

from __future__ import annotations

import numpy as np

from snhc.content.diagnostics import Diagnostic
from snhc.content.geometry.mesh import Mesh, empty_mesh, face_normals, unit
from snhc.content.geometry.normals import corner_normals, weld
from snhc.content.geometry.polygons import (
    Work,
    clip_units,
    convex_polygons,
    fans,
    triangulate_polygon,
    triangulate_quads,
)

# Ear clipping costs n² or more: a concave polygon of more corners is fanned (real models: at
# most 5 corners). Convex polygons of any size are fanned as the ear clipper would.
MAX_EAR_CLIP = 256  # polygon vertices; larger concave polygons are fanned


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
    warn: list[Diagnostic],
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
        warn.append(Diagnostic("geometry/normal-index",
                               "normalIndex does not match coordIndex; normals recomputed"))
        return None
    for f, n in zip(faces, out, strict=True):
        if len(n) != len(f) or (len(n) and (n.max() >= num_normals or n.min() < 0)):
            warn.append(Diagnostic("geometry/normal-index",
                                   "normal indices out of range; normals recomputed"))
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


def _in_bulk(
    coords: np.ndarray, faces: list[np.ndarray], lengths: np.ndarray
) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray]:
    """Triangles, quads and convex polygons, in numpy: their face-local corners and faces
    (lists of arrays), and the faces left to the ear clipper."""
    tri = np.flatnonzero(lengths == 3)
    quad = np.flatnonzero(lengths == 4)
    quads = np.array([faces[f] for f in quad], np.int64).reshape(-1, 4)
    corners = [np.tile(_TRIANGLE, (len(tri), 1)), triangulate_quads(coords[quads]).reshape(-1, 3)]
    owner = [tri, np.repeat(quad, 2)]
    big = np.flatnonzero(lengths > 4)
    if len(big):
        convex = convex_polygons(coords[np.concatenate([faces[f] for f in big])], lengths[big])
        local, which = fans(lengths[big[convex]])
        corners.append(local)
        owner.append(big[convex][which])
        big = big[~convex]
    return corners, owner, big


def _triangulate_faces(
    coords: np.ndarray, faces: list[np.ndarray], warn: list[Diagnostic], work: Work | None
) -> tuple[np.ndarray, ...]:
    """Face-local corner numbers (T, 3) of every triangle, and the face (T,) it came from."""
    lengths = np.array([len(f) for f in faces])
    corners, owner, left = _in_bulk(coords, faces, lengths)
    if work is not None:  # charged before any is clipped (larger polygons are fanned)
        work.spend(clip_units(lengths[left][lengths[left] <= MAX_EAR_CLIP]))
    huge = 0
    for f in left:
        if lengths[f] > MAX_EAR_CLIP:  # ear clipping costs n² or more: fan it
            n = int(lengths[f])
            local = np.c_[np.zeros(n - 2, np.int64), np.arange(1, n - 1), np.arange(2, n)]
            huge += 1
        else:
            local = triangulate_polygon(coords[faces[f]])
        corners.append(local)
        owner.append(np.full(len(local), f))
    if huge:
        warn.append(Diagnostic("geometry/fanned", f"{huge} polygon(s) of more than "
                               f"{MAX_EAR_CLIP} vertices fanned from their first vertex "
                               "(taken as convex)"))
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
    warnings: list[Diagnostic] | None = None,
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
        warn.append(Diagnostic("geometry/bad-faces", f"{len(faces) - len(ok)} face(s) with "
                               "fewer than 3 vertices or bad indices skipped"))
    faces = [faces[k][:: 1 if ccw else -1] for k in ok]
    if nidx is not None:
        nidx = [nidx[k][:: 1 if ccw else -1] for k in ok]
    if not faces:
        return empty_mesh()
    pnormals = polygon_normals(coords, faces)
    keep = np.flatnonzero(np.any(pnormals != 0, axis=1))
    if len(keep) < len(faces):
        warn.append(Diagnostic("geometry/degenerate-faces",
                               f"{len(faces) - len(keep)} degenerate (zero-area) face(s) dropped"))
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
