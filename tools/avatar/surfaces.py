"""Closed smooth surfaces for authoring: tapered capsules, lofts of superellipses, ellipsoids.

Each is a `content.geometry.Mesh` of shared vertices with smooth normals (`smooth_mesh`).
"""

from __future__ import annotations

import math

import numpy as np

from snhc.content.geometry import Mesh, concat, smooth_mesh, unit

MIRROR_X = np.diag([-1.0, 1.0, 1.0, 1.0])  # the body's median plane (x -> -x)


def mirrored(mesh: Mesh) -> Mesh:
    """The mirror image through the body's median plane, still facing outward."""
    return mesh.transformed(MIRROR_X)


def merge(meshes: list[Mesh]) -> Mesh:
    """One mesh holding all of `meshes`."""
    return concat(meshes)


# --- surfaces --------------------------------------------------------------------------------
# Every surface is a stack of rings around an axis t. A ring is a superellipse with radii
# (ru, rv) along the frame (u, v = t x u); a ring of radius 0 is a single pole vertex. With
# that frame, triangles (a, b, c) taken in ring order wind counter-clockwise seen from outside.


def frame(t: np.ndarray, u_ref: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Right-handed (t, u, v): u is `u_ref` made perpendicular to t, v = t x u."""
    t = unit(np.asarray(t, float))
    u = unit(u_ref - np.dot(u_ref, t) * t)
    return t, u, np.cross(t, u)


def rings_mesh(centres, ru, rv, axes, m: int, power: float = 2.0) -> Mesh:
    """A closed surface through rings (R >= 3); the first and last must have radius 0."""
    t, u, v = axes
    theta = np.linspace(0.0, 2 * math.pi, m, endpoint=False)
    c, s = np.cos(theta), np.sin(theta)
    e = 2.0 / power  # superellipse: |cos|^e, |sin|^e keep the sign
    cu, sv = np.sign(c) * np.abs(c) ** e, np.sign(s) * np.abs(s) ** e
    centres = np.asarray(centres, float)
    body = slice(1, len(centres) - 1)
    ring = (centres[body, None, :] + np.asarray(ru)[body, None, None] * cu[None, :, None] * u
            + np.asarray(rv)[body, None, None] * sv[None, :, None] * v)
    positions = np.concatenate([centres[:1], ring.reshape(-1, 3), centres[-1:]])
    n_rings = len(centres) - 2
    k = np.arange(m)
    k1 = (k + 1) % m
    tris = [np.stack([np.zeros(m, int), 1 + k1, 1 + k], axis=1)]  # start pole
    for i in range(n_rings - 1):
        a, b = 1 + i * m + k, 1 + i * m + k1
        c2, d = b + m, a + m
        tris += [np.stack([a, b, c2], axis=1), np.stack([a, c2, d], axis=1)]
    last = 1 + (n_rings - 1) * m
    end = len(positions) - 1
    tris.append(np.stack([np.full(m, end), last + k, last + k1], axis=1))
    return smooth_mesh(positions, np.concatenate(tris))


def smooth(xs, ys, x: np.ndarray) -> np.ndarray:
    """Cubic Hermite curve through the keys (xs, ys), finite-difference tangents; ys (K, d)."""
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    slope = np.gradient(ys, xs, axis=0)
    i = np.clip(np.searchsorted(xs, x) - 1, 0, len(xs) - 2)
    h = xs[i + 1] - xs[i]
    s = np.clip((x - xs[i]) / h, 0.0, 1.0)
    if ys.ndim == 2:
        s, h = s[:, None], h[:, None]
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * ys[i] + (s3 - 2 * s2 + s) * h * slope[i]
            + (-2 * s3 + 3 * s2) * ys[i + 1] + (s3 - s2) * h * slope[i + 1])


def _dome(n: int, flat: float) -> tuple[np.ndarray, np.ndarray]:
    """Offsets (0 .. `flat`, outward) and radius factors (1 .. 0) of a cap's rings, pole last."""
    phi = np.linspace(0.0, math.pi / 2, n + 1)[1:]
    return np.sin(phi) * flat, np.cos(phi)


def limb(a, b, keys, m: int = 20, rows: int = 12, u_ref=(1.0, 0.0, 0.0), cap: int = 4,
         power: float = 2.0, caps: tuple[float, float] = (1.0, 1.0)) -> Mesh:
    """A tapered capsule along a -> b.

    `keys` are (s, ru, rv): s is the fraction of |ab| (it may run past 0 or 1), ru and rv the
    radii across and front-back. Each end gets a cap: `caps` scales its height (1 = round,
    small = flat, as at a sleeve's hem).
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    axes = frame(b - a, np.asarray(u_ref, float))
    length = float(np.linalg.norm(b - a))
    ks = np.asarray(keys, float)
    s = np.linspace(ks[0, 0], ks[-1, 0], rows)
    r = smooth(ks[:, 0], ks[:, 1:], s)
    d0, f0 = _dome(cap, caps[0] * float(r[0].mean()))
    d1, f1 = _dome(cap, caps[1] * float(r[-1].mean()))
    dist = np.concatenate([s[0] * length - d0[::-1], s * length, s[-1] * length + d1])
    ru = np.concatenate([r[0, 0] * f0[::-1], r[:, 0], r[-1, 0] * f1])
    rv = np.concatenate([r[0, 1] * f0[::-1], r[:, 1], r[-1, 1] * f1])
    return rings_mesh(a + dist[:, None] * axes[0], ru, rv, axes, m, power)


def loft(axis, u_ref, keys, lo: float, hi: float, m: int = 28, step: float = 0.012,
         power: float = 2.0, overlap: float = 0.0, cap: int = 3,
         caps: tuple[float, float] = (0.35, 0.35)) -> Mesh:
    """The part lo..hi of a body of revolution-like loft along `axis` (a unit body axis).

    `keys` rows are (s, cu, cv, ru, rv): position along the axis, the centre's offset along
    u and v, and the radii. `overlap` extends the part past lo and hi, shrinking it slightly
    there, so that neighbouring parts hide the seam when a joint turns.
    """
    axes = frame(np.asarray(axis, float), np.asarray(u_ref, float))
    t, u, v = axes
    ks = np.asarray(keys, float)
    lo, hi = max(lo, ks[0, 0]), min(hi, ks[-1, 0])
    a, b = max(lo - overlap, ks[0, 0]), min(hi + overlap, ks[-1, 0])
    fine = step / 2  # the tuck-in needs a few rings to stay smooth
    parts = [_steps(a, lo, fine), _steps(lo, hi, step), _steps(hi, b, fine)]
    s = np.unique(np.concatenate(parts))  # rings at lo and hi exactly
    prof = smooth(ks[:, 0], ks[:, 1:], s)
    # Past lo and hi the part tucks inside its neighbour, by up to 1.5 %; the quadratic start
    # keeps its surface (and normals) smooth where the neighbour takes over.
    past = np.clip((lo - s) / overlap, 0, 1) + np.clip((s - hi) / overlap, 0, 1) if overlap else 0
    shrink = 1.0 - 0.015 * np.square(past)
    centre = s[:, None] * t + prof[:, 0:1] * u + prof[:, 1:2] * v
    ru, rv = prof[:, 2] * shrink, prof[:, 3] * shrink
    d0, f0 = _dome(cap, caps[0] * float(min(ru[0], rv[0])))
    d1, f1 = _dome(cap, caps[1] * float(min(ru[-1], rv[-1])))
    centres = np.concatenate([centre[0] - d0[::-1, None] * t, centre, centre[-1] + d1[:, None] * t])
    rus = np.concatenate([ru[0] * f0[::-1], ru, ru[-1] * f1])
    rvs = np.concatenate([rv[0] * f0[::-1], rv, rv[-1] * f1])
    return rings_mesh(centres, rus, rvs, axes, m, power)


def _steps(a: float, b: float, step: float) -> np.ndarray:
    """Evenly spaced points from a to b inclusive, at most `step` apart."""
    return np.linspace(a, b, max(2, int(math.ceil((b - a) / step)) + 1)) if b > a else np.array([a])


def ellipsoid(centre, radii, m: int = 20, rows: int = 12) -> Mesh:
    """An ellipsoid with axis-aligned radii (rx, ry, rz), poles on the y axis."""
    cx, cy, cz = centre
    rx, ry, rz = radii
    phi = np.linspace(-math.pi / 2, math.pi / 2, rows + 1)
    ys = cy + ry * np.sin(phi)
    cos = np.cos(phi)
    cos[[0, -1]] = 0.0
    centres = np.stack([np.full_like(ys, cx), ys, np.full_like(ys, cz)], axis=1)
    axes = frame(np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0]))  # u = +x, v = -z
    return rings_mesh(centres, rx * cos, rz * cos, axes, m)


