"""The four VRML primitives (Box, Sphere, Cylinder, Cone) as meshes with exact normals."""

from __future__ import annotations

import math

import numpy as np

from snhc.content.geometry.mesh import Mesh, concat, face_normals, unit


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
