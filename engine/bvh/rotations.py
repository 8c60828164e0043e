"""Rotation matrices for retargeting, vectorised over frames: every function takes (..., 3)
vectors or (..., 3, 3) matrices. Angles are radians about +X, +Y, +Z (index 0, 1, 2)."""

from __future__ import annotations

import numpy as np

from snhc.engine.bvh.reader import axis_rotation


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-300)


def turned(turn: np.ndarray, m: np.ndarray) -> np.ndarray:
    """turn · m · turnᵀ for (..., 3, 3) m and one (3, 3) turn: m seen in turned axes. As two
    plain matrix products on rows (a broadcast `turn @ m` is several times slower)."""
    shape = m.shape
    right = (m.reshape(-1, 3) @ turn.T).reshape(shape)  # m · turnᵀ
    both = np.swapaxes(right, -1, -2).reshape(-1, 3) @ turn.T  # (turn · m · turnᵀ)ᵀ
    return np.swapaxes(both.reshape(shape), -1, -2)


def axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues: (..., 3) unit axes, (...) angles -> (..., 3, 3)."""
    x, y, z = np.moveaxis(axis, -1, 0)
    c, s = np.cos(angle), np.sin(angle)
    t = 1.0 - c
    return np.stack([
        np.stack([c + x * x * t, x * y * t - z * s, x * z * t + y * s], -1),
        np.stack([y * x * t + z * s, c + y * y * t, y * z * t - x * s], -1),
        np.stack([z * x * t - y * s, z * y * t + x * s, c + z * z * t], -1),
    ], -2)


def between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit a onto unit b (half a turn about a perpendicular axis
    when they are opposite)."""
    a, b = np.broadcast_arrays(unit(a), unit(b))
    cross = np.cross(a, b)
    sin = np.linalg.norm(cross, axis=-1)
    cos = np.sum(a * b, axis=-1)
    # opposite vectors: any axis perpendicular to a
    other = np.where(np.abs(a[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    fallback = unit(np.cross(a, other))
    axis = np.where((sin < 1e-12)[..., None], fallback, cross / np.maximum(sin, 1e-300)[..., None])
    return axis_angle(axis, np.arctan2(sin, cos))


def signed_angle(a: np.ndarray, b: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """The angle about unit `axis` that turns a's projection onto b's (0 where one vanishes)."""
    along_a = np.sum(a * axis, axis=-1, keepdims=True)
    along_b = np.sum(b * axis, axis=-1, keepdims=True)
    pa, pb = a - along_a * axis, b - along_b * axis
    return np.arctan2(np.sum(axis * np.cross(pa, pb), axis=-1), np.sum(pa * pb, axis=-1))


def euler(m: np.ndarray, order: str) -> np.ndarray:
    """(..., 3, 3) -> (..., 3) angles (a, b, c) with m = R_i(a)·R_j(b)·R_k(c), order "ijk"
    a permutation of "xyz" (outermost first). At gimbal lock (|b| = 90°) c is 0."""
    i, j, k = ("xyz".index(c) for c in order)
    s = 1.0 if (j - i) % 3 == 1 else -1.0  # +1 for the cyclic orders xyz, yzx, zxy
    b = np.arcsin(np.clip(s * m[..., i, k], -1.0, 1.0))
    a = np.arctan2(-s * m[..., j, k], m[..., k, k])
    c = np.arctan2(-s * m[..., i, j], m[..., i, i])
    locked = np.cos(b) < 1e-7
    if np.any(locked):  # m = R_i(a)·R_j(b): R_i(a) turns e_j to m's column j
        a = np.where(locked, np.arctan2(s * m[..., k, j], m[..., j, j]), a)
        c = np.where(locked, 0.0, c)
    return np.stack([a, b, c], axis=-1)


def compose(axes: list[int], angles: np.ndarray) -> np.ndarray:
    """R_axes[0](angles[..., 0]) · R_axes[1](angles[..., 1]) · ... -> (..., 3, 3)."""
    out = np.broadcast_to(np.eye(3), (*angles.shape[:-1], 3, 3)).copy()
    for n, axis in enumerate(axes):
        out = out @ axis_rotation(axis, angles[..., n])
    return out


def two_axis(m: np.ndarray, rest: np.ndarray, outer: int, inner: int) -> np.ndarray:
    """Angles (a, b) about body axes `outer`, `inner` with R_outer(a)·R_inner(b)·rest = m·rest
    exactly where that direction is reachable (Paden-Kahan subproblem 2), else the nearest;
    of the two solutions, the one whose rotation is closest to m. Returns (..., 2)."""
    e1, e2 = np.eye(3)[outer], np.eye(3)[inner]
    e3 = np.cross(e1, e2)
    rest = unit(rest)
    target = m @ rest
    alpha = target @ e1
    beta = float(rest @ e2)
    gamma = np.sqrt(np.maximum(1.0 - alpha**2 - beta**2, 0.0))
    best = None
    for sign in (1.0, -1.0):
        mid = unit(alpha[..., None] * e1 + beta * e2 + sign * gamma[..., None] * e3)
        angles = np.stack([signed_angle(mid, target, e1),
                           signed_angle(np.broadcast_to(rest, mid.shape), mid, e2)], axis=-1)
        fit = np.einsum("...ij,...ij->...", compose([outer, inner], angles), m)  # trace(Rᵀm)
        if best is None:
            best, best_fit = angles, fit
        else:
            better = fit > best_fit
            best = np.where(better[..., None], angles, best)
    assert best is not None
    return best


def twist_angle(m: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """The twist of m about unit `axis` (swing-twist split: m = swing · twist)."""
    other = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    p = unit(np.cross(axis, other))
    swing = between(np.broadcast_to(axis, m.shape[:-1]), m @ axis)
    twisted = np.swapaxes(swing, -1, -2) @ m @ p
    return signed_angle(np.broadcast_to(p, twisted.shape), twisted, axis)

