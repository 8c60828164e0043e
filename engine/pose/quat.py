"""Vectorised unit quaternions (w, x, y, z): every function works on arrays of shape (..., 4)."""

from __future__ import annotations

import numpy as np

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def from_axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotation by `angle` (radians, shape S) about unit `axis` (shape S + (3,))."""
    half = 0.5 * np.asarray(angle, dtype=np.float64)
    axis = np.asarray(axis, dtype=np.float64)
    return np.concatenate([np.cos(half)[..., None], np.sin(half)[..., None] * axis], axis=-1)


def conjugate(q: np.ndarray) -> np.ndarray:
    """The inverse rotation of unit quaternions: (w, -x, -y, -z)."""
    return np.asarray(q, dtype=np.float64) * np.array([1.0, -1.0, -1.0, -1.0])


def multiply(a: np.ndarray, b: np.ndarray, axis: int = -1) -> np.ndarray:
    """Hamilton product a·b: the rotation b first, then a (like matrices A·B). The components
    lie along `axis` (the batched pose path keeps them first: axis=0)."""
    aw, ax, ay, az = np.moveaxis(a, axis, 0)
    bw, bx, by, bz = np.moveaxis(b, axis, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=axis,
    )


def ordered_product(q: np.ndarray) -> np.ndarray:
    """q[..., 0, :] · q[..., 1, :] · ... · q[..., S-1, :], by pairwise halving (log2 S steps)."""
    while q.shape[-2] > 1:
        if q.shape[-2] % 2:
            pad = np.broadcast_to(IDENTITY, (*q.shape[:-2], 1, 4))
            q = np.concatenate([q, pad], axis=-2)
        q = multiply(q[..., 0::2, :], q[..., 1::2, :])
    return q[..., 0, :]


def slerp(q0: np.ndarray, q1: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """Spherical interpolation along the shortest arc; alpha broadcasts against q0[..., 0]."""
    alpha = np.asarray(alpha, dtype=np.float64)[..., None]
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(dot < 0.0, -q1, q1)  # q and -q are the same rotation: take the short way
    dot = np.minimum(np.abs(dot), 1.0)
    theta = np.arccos(dot)
    sin_theta = np.sin(theta)
    near = sin_theta < 1e-6  # (almost) the same rotation: a normalised lerp is exact enough
    safe = np.where(near, 1.0, sin_theta)
    w0 = np.where(near, 1.0 - alpha, np.sin((1.0 - alpha) * theta) / safe)
    w1 = np.where(near, alpha, np.sin(alpha * theta) / safe)
    out = w0 * q0 + w1 * q1
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def to_matrix(q: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """(..., 4) unit quaternions -> (..., 3, 3) rotation matrices (written into `out` if given,
    which may be the upper-left block of a (..., 4, 4) array)."""
    if out is None:
        out = np.empty((*q.shape[:-1], 3, 3))
    w, x, y, z = np.ascontiguousarray(np.moveaxis(q, -1, 0))  # contiguous components: faster
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    out[..., 0, 0] = 1 - 2 * (yy + zz)
    out[..., 0, 1] = 2 * (xy - wz)
    out[..., 0, 2] = 2 * (xz + wy)
    out[..., 1, 0] = 2 * (xy + wz)
    out[..., 1, 1] = 1 - 2 * (xx + zz)
    out[..., 1, 2] = 2 * (yz - wx)
    out[..., 2, 0] = 2 * (xz - wy)
    out[..., 2, 1] = 2 * (yz + wx)
    out[..., 2, 2] = 1 - 2 * (xx + yy)
    return out


def from_matrix(m: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) unit quaternions, the inverse of `to_matrix`:
    from the largest of the four diagonal combinations (stable for every angle), w >= 0."""
    t = np.stack([1 + m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2],
                  1 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2],
                  1 - m[..., 0, 0] + m[..., 1, 1] - m[..., 2, 2],
                  1 - m[..., 0, 0] - m[..., 1, 1] + m[..., 2, 2]], -1)
    pick = np.argmax(t, axis=-1)
    rows = (
        (t[..., 0], m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0],
         m[..., 1, 0] - m[..., 0, 1]),
        (m[..., 2, 1] - m[..., 1, 2], t[..., 1], m[..., 0, 1] + m[..., 1, 0],
         m[..., 0, 2] + m[..., 2, 0]),
        (m[..., 0, 2] - m[..., 2, 0], m[..., 0, 1] + m[..., 1, 0], t[..., 2],
         m[..., 1, 2] + m[..., 2, 1]),
        (m[..., 1, 0] - m[..., 0, 1], m[..., 0, 2] + m[..., 2, 0], m[..., 1, 2] + m[..., 2, 1],
         t[..., 3]),
    )
    out = np.zeros((*m.shape[:-2], 4))
    for k, comps in enumerate(rows):
        out = np.where((pick == k)[..., None], np.stack(comps, -1), out)
    out /= np.linalg.norm(out, axis=-1, keepdims=True)
    return out * np.where(out[..., :1] < 0, -1.0, 1.0)  # w >= 0: one of q, -q
