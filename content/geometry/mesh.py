"""The triangle mesh every geometry node becomes, and the normals of its faces.

A face normal is the cross product of two edge vectors of the triangle, normalised (the
paper's rule); `smooth_mesh` averages them at shared vertices.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
