"""Vertex normals with a crease angle, and the welding of corners into vertices.

A vertex normal is the plain average of the unit normals of the faces that share the vertex.
VRML's `creaseAngle` limits that average to faces whose normals are less than the crease
angle apart from the face in question, so sharp edges stay sharp; the vertex is split
wherever its corners end up with different normals.
"""

from __future__ import annotations

import math

import numpy as np

from snhc.content.diagnostics import Diagnostic
from snhc.content.geometry.mesh import Mesh, empty_mesh, unit

# Corner normals closer than this (per component) share one vertex.
_NORMAL_QUANTUM = 1e-4
# Faces at one vertex compared for crease-angle smoothing (valence² work; real models: at
# most 28); a vertex with more is shaded flat.
MAX_SMOOTH_FACES = 256
_PAIRS_PER_CHUNK = 1 << 22


def corner_normals(
    corner_vertex: np.ndarray,
    corner_face: np.ndarray,
    fnormals: np.ndarray,
    crease_angle: float,
    warnings: list[Diagnostic] | None = None,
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
        warnings.append(Diagnostic("geometry/crowded-vertex", f"{int(crowded.sum())} vertex(es) "
                                   f"shared by more than {MAX_SMOOTH_FACES} faces shaded flat"))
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
