"""The pose layer: joint graph, BAP -> joint rotations (with the fold rule), sampling, FK.

    graph = JointGraph.from_body(body)                 # order="zxy": R = Rz·Rx·Ry
    pose = ClipBinding(read_bap(path), graph).sample(t, loop=True)
    world = forward_kinematics(graph, pose)            # (N, J, 4, 4)
    palette = skinning_matrices(graph, world)          # (N, J, 4, 4) float32

    batch = PoseBatch(graph, 1000, binding.turning)    # a crowd: the same numbers, batched
    batch.sample([(binding, times, True)]); palettes = batch.solve()

Quaternions are (w, x, y, z). See docs/pose.md.
"""

from snhc.engine.pose.batch import PoseBatch
from snhc.engine.pose.binding import ClipBinding, Pose, pose_from_values, rest_pose
from snhc.engine.pose.fk import (
    forward_kinematics,
    joint_positions,
    local_matrices,
    skinning_matrices,
    transform_points,
)
from snhc.engine.pose.graph import DEFAULT_ORDER, ORDERS, JointGraph
from snhc.engine.pose.plan import PosePlan

__all__ = [
    "DEFAULT_ORDER", "ORDERS", "ClipBinding", "JointGraph", "Pose", "PoseBatch", "PosePlan",
    "forward_kinematics", "joint_positions", "local_matrices", "pose_from_values", "rest_pose",
    "skinning_matrices", "transform_points",
]
