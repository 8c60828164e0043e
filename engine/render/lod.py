"""Which characters a frame draws, and at which level of detail (numpy, no GL).

Each character's box is worked out from its palette: the rest-pose box of the vertices each
joint moves (`mesh.joint_boxes`), carried by that joint's matrix. A character whose box and
whose shadow's box both lie outside the view frustum is culled. A drawn one gets the coarsest
level of detail whose error, seen from the camera at the box's nearest depth, covers at most
`LOD_PIXELS` pixels. docs/rendering.md, "Levels of detail and culling".
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from snhc.engine.cache import IdentityCache

if TYPE_CHECKING:
    from snhc.content.model import Body, Lod
    from snhc.engine.render.camera import Camera

LOD_PIXELS = 1.0  # the largest error on screen a level may show, in pixels
# ... and a shadow: its shape on the floor is flat and 45 % dark, but the lowest level for the
# nearest characters would detach a close-up figure's shadow from its feet and drop an arm
SHADOW_PIXELS = 4.0

_MADE: IdentityCache[Body, list[Lod]] = IdentityCache()


def lods_of(body: Body) -> list[Lod]:
    """`body.lods` if it has them (a content pack's, made at pack time), else its levels made
    once (`content.lod.make_lods`) and kept for as long as the body lives."""
    from snhc.content.lod import fits, make_lods

    if body.lods and fits(body, body.lods):
        return body.lods
    return _MADE.get(body, make_lods)


def character_boxes(palettes: np.ndarray, joint_boxes: np.ndarray,
                    used: np.ndarray) -> np.ndarray:
    """(N, 2, 3) box around each character: palettes (N, J, 4, 4), the rest-pose box of the
    vertices each joint moves (J, 2, 3, `mesh.joint_boxes`) and which joints move any (J,).
    Each joint's box is carried by its matrix (centre moved, half extents through |R|)."""
    joints = np.flatnonzero(used)
    lo, hi = joint_boxes[joints, 0], joint_boxes[joints, 1]
    centre = np.ones((len(joints), 4), np.float32)  # homogeneous rest centres of the boxes
    centre[:, :3] = (lo + hi) / 2
    half = ((hi - lo) / 2).astype(np.float32)
    carried = palettes[:, joints, :3, :]  # (N, J', 3, 4)
    middle = np.einsum("njik,jk->nji", carried, centre)
    reach = np.einsum("njik,jk->nji", np.abs(carried[..., :3]), half)
    return np.stack([(middle - reach).min(axis=1), (middle + reach).max(axis=1)], axis=1)


def frustum_planes(view_projection: np.ndarray) -> np.ndarray:
    """(6, 4) planes (a, b, c, d), inside where a x + b y + c z + d >= 0 (Gribb & Hartmann)."""
    m = np.asarray(view_projection, np.float64)
    return np.stack([m[3] + m[0], m[3] - m[0], m[3] + m[1], m[3] - m[1], m[3] + m[2],
                     m[3] - m[2]])


def in_view(boxes: np.ndarray, planes: np.ndarray) -> np.ndarray:
    """(N,) whether each box reaches inside every plane (its farthest corner along the plane's
    normal is inside): conservative, a box near a frustum corner may pass."""
    lo, hi = boxes[:, 0], boxes[:, 1]
    n = planes[:, :3]
    far = np.where(n[None] > 0, hi[:, None], lo[:, None])  # (N, 6, 3)
    return ((far * n[None]).sum(axis=2) + planes[None, :, 3] >= 0).all(axis=1)


def shadow_boxes(boxes: np.ndarray, light: np.ndarray, floor_y: float) -> np.ndarray:
    """(N, 2, 3) boxes around each box's planar shadow: its corners slid along the light
    `light` (travelling downward) onto the floor, as the shadow pass slides each vertex."""
    lo, hi = boxes[:, 0], boxes[:, 1]
    corners = np.stack([np.stack([xs[:, 0], ys[:, 1], zs[:, 2]], axis=1)
                        for xs in (lo, hi) for ys in (lo, hi) for zs in (lo, hi)], axis=1)
    step = (corners[..., 1] - floor_y) / min(float(light[1]), -1e-3)
    flat = corners - step[..., None] * np.asarray(light)[None, None]
    return np.stack([flat.min(axis=1), flat.max(axis=1)], axis=1)


def pixels_per_unit(boxes: np.ndarray, camera: Camera, height: int) -> np.ndarray:
    """(N,) how many pixels one model unit covers at each box's nearest depth (at least the
    near plane): the scale at which its level's error shows."""
    _, _, back = camera.basis()
    centre = boxes.mean(axis=1)
    radius = np.linalg.norm(boxes[:, 1] - boxes[:, 0], axis=1) / 2
    depth = (camera.eye - centre) @ back - radius
    depth = np.maximum(depth, camera.near_far[0])
    return (height / 2) / (math.tan(camera.fov_y / 2) * depth)


def choose_levels(errors: np.ndarray, scale: np.ndarray, pixels: float = LOD_PIXELS) -> np.ndarray:
    """(N,) level per character: 0 is the full mesh, k the k-th of the levels whose `errors`
    (L,) grow; the coarsest whose error times `scale` (N,) stays within `pixels`."""
    fine = np.asarray(errors)[None, :] * scale[:, None] <= pixels  # (N, L)
    return np.cumprod(fine, axis=1).sum(axis=1)  # the leading run: level k needs all before
