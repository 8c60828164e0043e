"""The pose layer: joint graph, BAP -> joint rotations (with the fold rule), sampling, FK.

    graph = JointGraph.from_body(body)                 # order="zxy": R = Rz·Rx·Ry
    pose = ClipBinding(read_bap(path), graph).sample(t, loop=True)
    world = forward_kinematics(graph, pose)            # (N, J, 4, 4)
    palette = skinning_matrices(graph, world)          # (N, J, 4, 4) float32

Quaternions are (w, x, y, z). See docs/pose.md.
"""

from snhc.engine.pose.binding import ClipBinding, Pose, pose_from_values, rest_pose
from snhc.engine.pose.fk import (
    forward_kinematics,
    joint_positions,
    local_matrices,
    skinning_matrices,
    transform_points,
)
from snhc.engine.pose.graph import DEFAULT_ORDER, ORDERS, JointGraph

__all__ = [
    "DEFAULT_ORDER", "ORDERS", "ClipBinding", "JointGraph", "Pose", "forward_kinematics",
    "joint_positions", "local_matrices", "pose_from_values", "rest_pose", "skinning_matrices",
    "transform_points",
]
