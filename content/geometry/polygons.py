"""Ear clipping of one planar polygon, convex or concave, and the per-file budget for it."""

from __future__ import annotations

import numpy as np

# Ear clipping a polygon of n >= 5 corners takes a projection and n - 3 clips, each a few
# numpy calls over up to n points: about 400 + (n - 3) (n + 40) units of roughly a
# microsecond (`clip_units`). Only the polygons that need it are charged: quads go in bulk
# (`triangulate_quads`), and so do convex polygons of any size (`convex_polygons`, `fans`).
# A file's polygons are charged before any is clipped, so this bounds its ear clipping to
# seconds (5 000 concave spirals of 256 corners took 313 s); a concave pentagon costs 490.
MAX_EAR_CLIP_WORK = 2_000_000


def clip_units(corners: np.ndarray) -> int:
    """The ear-clipping cost of polygons with these corner counts (5 or more; triangles and
    quads are taken in bulk)."""
    n = corners[corners > 4].astype(np.int64)
    return int(np.sum(400 + (n - 3) * (n + 40)))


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



def _plane_axes(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """In-plane axes (u, v) of polygons with these (K, 3) Newell normals, and which are flat
    (no normal: their points are taken as they are), as `_project_2d` makes them for one."""
    length = np.linalg.norm(normal, axis=1)
    flat = length < 1e-30
    n = normal / np.where(flat, 1.0, length)[:, None]
    helper = np.where((np.abs(n[:, 0]) < 0.9)[:, None], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    u = np.cross(helper, n)
    u /= np.where(flat, 1.0, np.linalg.norm(u, axis=1))[:, None]
    return u, np.cross(n, u), flat

def _cross2(o: np.ndarray, a: np.ndarray, b: np.ndarray):
    """The turn o → a → b (> 0: counter-clockwise), for points (2,) or rows of points (Q, 2)."""
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) - (a[..., 1] - o[..., 1]) * (
        b[..., 0] - o[..., 0])


def _any_inside(q: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> bool:
    """Whether any of the points q (k, 2) lies inside or on the triangle a b c (ccw)."""
    qx, qy = q[:, 0], q[:, 1]
    inside = (b[0] - a[0]) * (qy - a[1]) - (b[1] - a[1]) * (qx - a[0]) >= 0
    inside &= (c[0] - b[0]) * (qy - b[1]) - (c[1] - b[1]) * (qx - b[0]) >= 0
    inside &= (a[0] - c[0]) * (qy - c[1]) - (a[1] - c[1]) * (qx - c[0]) >= 0
    return bool(inside.any())


# For an ear at corner k of a quad: the triangle (k-1, k, k+1), the corner left to test inside
# it, and the triangle that remains, exactly as the ear clipper below takes them.
_QUAD_EARS = [((3, 0, 1), 2, (1, 2, 3)), ((0, 1, 2), 3, (0, 2, 3)),
              ((1, 2, 3), 0, (0, 1, 3)), ((2, 3, 0), 1, (0, 1, 2))]


def triangulate_quads(points: np.ndarray) -> np.ndarray:
    """`triangulate_polygon` for many quads at once: (Q, 4, 3) points → (Q, 2, 3) indices.

    The same projection, the same first ear and the same fan for a degenerate quad, in numpy
    over all the quads: a mesh of quads costs no Python loop per face.
    """
    pts = np.asarray(points, np.float64).reshape(-1, 4, 3)
    nxt = np.roll(pts, -1, axis=1)
    x, y, z = pts[..., 0], pts[..., 1], pts[..., 2]
    nx, ny, nz = nxt[..., 0], nxt[..., 1], nxt[..., 2]
    terms = [(y - ny) * (z + nz), (z - nz) * (x + nx), (x - nx) * (y + ny)]
    normal = np.stack([((a[:, 0] + a[:, 1]) + a[:, 2]) + a[:, 3] for a in terms], axis=1)
    u, v, flat = _plane_axes(normal)
    p2 = np.stack([(pts @ u[:, :, None])[..., 0], (pts @ v[:, :, None])[..., 0]], axis=2)
    p2[flat] = pts[flat][..., :2]
    scale = np.maximum(np.ptp(p2, axis=1).max(axis=1), 1e-30)
    eps = 1e-12 * scale * scale
    out = np.tile(np.array([[0, 1, 2], [0, 2, 3]], np.int64), (len(pts), 1, 1))  # the fan
    todo = np.ones(len(pts), bool)
    for ear, other, rest in _QUAD_EARS:
        a, b, c, q = (p2[:, k] for k in (*ear, other))
        convex = _cross2(a, b, c) > eps
        inside = (_side(a, b, q) >= 0) & (_side(b, c, q) >= 0) & (_side(c, a, q) >= 0)
        take = todo & convex & ~inside
        out[take] = [ear, rest]
        todo &= ~take
    return out


def _side(a: np.ndarray, b: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Which side of the line a→b the points q lie on (> 0: left), for (Q, 2) arrays."""
    return (b[..., 0] - a[..., 0]) * (q[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (
        q[..., 0] - a[..., 0])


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


def convex_polygons(points: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Which polygons are strictly convex in their own plane, clear of rounding: (P,) bool.

    `points` (C, 3) holds every polygon's corners in order, `lengths` (P,) their counts (3 or
    more). Each is projected as `triangulate_polygon` projects it; it is convex when every
    corner turns left by more than a tolerance and the turns add up to one turn, not two.
    In a convex polygon no triangle of corners is smaller than the smallest corner's (three
    consecutive corners), so every test the ear clipper makes is then that far from a tie, and
    it takes the fan `fans` gives. Flat runs, spikes and tiny corners are left to the clipper.
    """
    lengths = np.asarray(lengths, np.int64)
    starts = np.r_[0, np.cumsum(lengths)[:-1]]
    nxt = np.arange(len(points)) + 1
    nxt[starts + lengths - 1] = starts
    p2, flat = _project_all(np.asarray(points, np.float64), nxt, starts, lengths)
    lo, hi = np.minimum.reduceat(p2, starts), np.maximum.reduceat(p2, starts)
    scale = (hi - lo).max(axis=1)
    reach = np.maximum(np.abs(lo), np.abs(hi)).max(axis=1)
    tol = 1e-9 * scale * (scale + reach)  # far above the clipper's eps and its rounding
    edge = p2[nxt] - p2  # the edge out of each corner
    into = np.empty_like(edge)
    into[nxt] = edge  # the edge into each corner
    turn = into[:, 0] * edge[:, 1] - into[:, 1] * edge[:, 0]
    sharp = np.minimum.reduceat(turn - np.repeat(tol, lengths), starts) > 0
    angle = np.arctan2(turn, np.sum(into * edge, axis=1))
    once = np.add.reduceat(angle, starts) < 3 * np.pi
    return ~flat & (scale > 0) & sharp & once


def _project_all(pts: np.ndarray, nxt: np.ndarray, starts: np.ndarray, lengths: np.ndarray):
    """`_project_2d` for many polygons at once (flat corners, `nxt` closing each one): the 2D
    corners (C, 2) and whether each polygon's Newell normal vanished (`_project_2d`'s xy)."""
    x, y, z = pts.T
    nx, ny, nz = pts[nxt].T
    terms = np.stack([(y - ny) * (z + nz), (z - nz) * (x + nx), (x - nx) * (y + ny)], axis=1)
    normal = np.add.reduceat(terms, starts, axis=0)
    u, v, flat = _plane_axes(normal)
    u, v = np.repeat(u, lengths, axis=0), np.repeat(v, lengths, axis=0)
    return np.stack([np.sum(pts * u, axis=1), np.sum(pts * v, axis=1)], axis=1), flat


def fans(lengths: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """What `triangulate_polygon` gives a convex polygon, for many at once: its first ear is
    always corner 0, then 1, ..., a fan from the last corner, (n-1, k, k+1), and the last
    three corners in order. Returns the face-local corners (T, 3) and each one's polygon (T,).
    """
    lengths = np.asarray(lengths, np.int64)
    owner = np.repeat(np.arange(len(lengths)), lengths - 2)
    n = lengths[owner]
    k = np.arange(len(owner)) - np.repeat(np.cumsum(lengths - 2) - (lengths - 2), lengths - 2)
    local = np.stack([n - 1, k, k + 1], axis=1)
    last = k == n - 3
    local[last] = np.stack([n - 3, n - 2, n - 1], axis=1)[last]
    return local, owner
