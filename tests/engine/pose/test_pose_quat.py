"""Quaternion helpers against rotation matrices built independently (Rodrigues' formula)."""

import numpy as np

from snhc.engine.pose import JointGraph, pose_from_values, quat
from snhc.engine.pose.binding import _AXES


def _rodrigues(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def test_axis_angle_product_and_matrix_agree_with_rodrigues():
    rng = np.random.default_rng(2)
    for _ in range(20):
        a, b = rng.normal(size=(2, 3))
        a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
        s, t = rng.uniform(-np.pi, np.pi, 2)
        qa, qb = quat.from_axis_angle(a, s), quat.from_axis_angle(b, t)
        np.testing.assert_allclose(quat.to_matrix(qa), _rodrigues(a, s), atol=1e-12)
        np.testing.assert_allclose(quat.to_matrix(quat.multiply(qa, qb)),
                                   _rodrigues(a, s) @ _rodrigues(b, t), atol=1e-12)


def test_ordered_product_keeps_the_order_for_any_length():
    rng = np.random.default_rng(3)
    for length in (1, 2, 3, 5, 8, 13):
        q = rng.normal(size=(4, length, 4))
        q /= np.linalg.norm(q, axis=-1, keepdims=True)
        expected = q[:, 0]
        for k in range(1, length):
            expected = quat.multiply(expected, q[:, k])
        np.testing.assert_allclose(quat.ordered_product(q), expected, atol=1e-12)


def test_slerp_hits_the_ends_and_moves_at_constant_speed():
    axis = np.array([0.0, 0.6, 0.8])
    q0, q1 = quat.from_axis_angle(axis, 0.2), quat.from_axis_angle(axis, 1.4)
    alphas = np.linspace(0, 1, 7)
    out = quat.slerp(np.broadcast_to(q0, (7, 4)), np.broadcast_to(q1, (7, 4)), alphas)
    expected = quat.from_axis_angle(axis, 0.2 + 1.2 * alphas)
    np.testing.assert_allclose(out, expected, atol=1e-12)
    same = quat.slerp(q0[None], q0[None], np.array([0.3]))  # identical ends: no 0/0
    np.testing.assert_allclose(same[0], q0, atol=1e-12)


def test_skipping_all_zero_baps_changes_nothing(nancy_body):
    """pose_from_values leaves zero BAPs out of the product; the full table gives the same."""
    graph = JointGraph.from_body(nancy_body)
    rng = np.random.default_rng(4)
    si = np.zeros((3, 296))
    used = rng.choice(186, size=40, replace=False)
    si[:, used] = rng.uniform(-1, 1, size=(3, 40))
    table = np.concatenate([quat.from_axis_angle(_AXES, si),
                            np.broadcast_to(quat.IDENTITY, (3, 1, 4))], axis=1)
    full = quat.ordered_product(table[:, graph.slots])
    np.testing.assert_allclose(pose_from_values(graph, si).rotations, full, atol=1e-12)
