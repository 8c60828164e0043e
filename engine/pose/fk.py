"""Forward kinematics over all joints and many characters at once, one depth level per step.

H-Anim rest frames are parallel to the body frame and every rest rotation is the identity, so a
joint's local transform is a rotation about its centre c: L = T(c)·R·T(-c), i.e. [R | c - R·c].
World transforms chain down the tree, W_j = W_parent · L_j, and a root also takes the BAP
translation: W_root = T(t)·L_root. The rest pose therefore gives W = I for every joint, and since
skinning needs W · inverse(W_rest), the skinning matrix is W itself (docs/pose.md).
"""

from __future__ import annotations

import numpy as np

from snhc.engine.pose import quat
from snhc.engine.pose.binding import Pose
from snhc.engine.pose.graph import JointGraph


def local_matrices(graph: JointGraph, pose: Pose) -> np.ndarray:
    """(N, J, 4, 4) local transforms: rotation about each joint centre (+ root translation)."""
    count, joints = pose.rotations.shape[:2]
    centers = graph.centers
    local = np.zeros((count, joints, 4, 4))
    rot = quat.to_matrix(pose.rotations, out=local[..., :3, :3])  # a view of local
    offset = local[..., :3, 3]  # a view
    offset[:] = centers - _apply(rot, centers)
    offset[:, graph.roots] += pose.translation[:, None, :]
    local[..., 3, 3] = 1.0
    return local


def _apply(rot: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(N, J, 3, 3) · (J, 3) -> (N, J, 3): three broadcast multiply-adds (einsum is 5x slower)."""
    return (rot[..., 0] * points[:, None, 0] + rot[..., 1] * points[:, None, 1]
            + rot[..., 2] * points[:, None, 2])


def forward_kinematics(graph: JointGraph, pose: Pose) -> np.ndarray:
    """(N, J, 4, 4) world transforms (body frame, model units) of every joint of N characters."""
    if pose.rotations.shape[1:] != (len(graph.names), 4):
        raise ValueError(f"pose has {pose.rotations.shape[1]} joints, graph {len(graph.names)}")
    world = local_matrices(graph, pose)  # roots are already world
    for level in graph.levels[1:]:
        world[:, level] = world[:, graph.parents[level]] @ world[:, level]
    return world


def skinning_matrices(graph: JointGraph, world: np.ndarray) -> np.ndarray:
    """(N, J, 4, 4) float32 palettes: world · inverse(rest world), and rest world is identity."""
    if world.shape[1:] != (len(graph.names), 4, 4):
        raise ValueError(f"world has shape {world.shape}, graph {len(graph.names)} joints")
    return np.ascontiguousarray(world, dtype=np.float32)


def joint_positions(graph: JointGraph, world: np.ndarray) -> np.ndarray:
    """(N, J, 3) world positions of the joint centres."""
    return _apply(world[..., :3, :3], graph.centers) + world[..., :3, 3]


def transform_points(world: np.ndarray, joint: int, points: np.ndarray) -> np.ndarray:
    """Rest-pose points (P, 3) rigidly attached to `joint` -> (N, P, 3) posed positions."""
    m = world[:, joint]
    return np.einsum("nab,pb->npa", m[:, :3, :3], points) + m[:, None, :3, 3]
