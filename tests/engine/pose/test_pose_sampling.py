"""ClipBinding.sample: header frame rate, slerp on the shortest arc, lerp, holding, looping."""

import numpy as np
import pytest

from snhc.content.bap import BapClip, by_name
from snhc.content.errors import SnhcError
from snhc.engine.pose import (
    ClipBinding,
    JointGraph,
    forward_kinematics,
    joint_positions,
    pose_from_values,
)

ELBOW = by_name("l_elbow_flexion").number - 1
TORSION = by_name("vc4_torsion").number - 1
LIFT = by_name("HumanoidRoot_tr_vertical").number - 1


def _clip(fps: float, **columns: list[int]) -> BapClip:
    """A clip whose named BAP columns hold the given file values (1e-5 rad, mm)."""
    frames = len(next(iter(columns.values())))
    values = np.zeros((frames, 296), dtype=np.int64)
    for name, column in columns.items():
        values[:, by_name(name).number - 1] = column
    return BapClip("3.1", "test", fps, values, values != 0, np.arange(frames), 186)


def _angle(q: np.ndarray) -> np.ndarray:
    """Rotation angle in degrees of (..., 4) unit quaternions."""
    return np.degrees(2 * np.arccos(np.minimum(np.abs(q[..., 0]), 1.0)))


@pytest.fixture
def nancy_graph(hanim_body) -> JointGraph:
    """The sampling rules need only some joints: the H-Anim default skeleton (no real data)."""
    return JointGraph.from_body(hanim_body)


@pytest.fixture
def real_nancy_graph(nancy_body) -> JointGraph:
    """Nancy's own 17 joints (real data): for what depends on her folds."""
    return JointGraph.from_body(nancy_body)


def test_frames_sit_at_k_over_fps_and_slerp_between(nancy_graph):
    deg = 1745.33  # file units per degree
    clip = _clip(10, l_elbow_flexion=[0, round(90 * deg), round(30 * deg)],
                 HumanoidRoot_tr_vertical=[0, 100, -50])
    binding = ClipBinding(clip, nancy_graph)
    assert binding.duration == pytest.approx(0.3)
    j = nancy_graph.index("l_elbow")
    times = np.array([0.0, 0.025, 0.05, 0.1, 0.15, 0.2])
    pose = binding.sample(times)
    assert pose.count == 6
    np.testing.assert_allclose(_angle(pose.rotations[:, j]), [0, 22.5, 45, 90, 60, 30], atol=1e-3)
    np.testing.assert_allclose(pose.translation[:, 1], [0, 0.025, 0.05, 0.1, 0.025, -0.05])
    # every other joint stays at the identity
    others = np.delete(pose.rotations, j, axis=1)
    np.testing.assert_allclose(others[..., 0], 1.0)


def test_holds_before_the_first_and_after_the_last_frame(nancy_graph):
    clip = _clip(25, l_elbow_flexion=[10000, 50000, 20000])
    binding = ClipBinding(clip, nancy_graph)
    j = nancy_graph.index("l_elbow")
    first, last = binding.frame_pose(0).rotations[0, j], binding.frame_pose(2).rotations[0, j]
    held = binding.sample(np.array([-5.0, -0.001, 0.08, 0.12, 100.0])).rotations[:, j]
    np.testing.assert_allclose(held[:2], [first, first])
    np.testing.assert_allclose(held[2:], [last, last, last])


def test_looping_wraps_with_period_frames_over_fps(nancy_graph):
    clip = _clip(10, vc4_torsion=[0, 20000, 40000, 60000])
    binding = ClipBinding(clip, nancy_graph)
    j = nancy_graph.index("vc4")
    t = np.array([0.05, 0.15, 0.27])
    inside = binding.sample(t, loop=True).rotations[:, j]
    for k in (1, 2, -3):
        np.testing.assert_allclose(binding.sample(t + k * 0.4, loop=True).rotations[:, j], inside,
                                   atol=1e-12)
    # in the last frame period the loop blends from the last frame back to frame 0
    wrap = binding.sample(np.array([0.3, 0.35, 0.4]), loop=True).rotations[:, j]
    np.testing.assert_allclose(_angle(wrap), np.degrees([0.6, 0.3, 0.0]), atol=1e-9)
    # without looping the same times hold the last frame
    held = binding.sample(np.array([0.35, 0.4]), loop=False).rotations[:, j]
    np.testing.assert_allclose(_angle(held), np.degrees([0.6, 0.6]), atol=1e-9)


def test_slerp_takes_the_shortest_arc(nancy_graph):
    # 170 deg and -170 deg about one axis are 20 deg apart through 180, not 340 through 0
    clip = _clip(1, vc4_torsion=[round(np.radians(170) * 1e5), round(np.radians(-170) * 1e5)])
    binding = ClipBinding(clip, nancy_graph)
    j = nancy_graph.index("vc4")
    mid = binding.sample(0.5).rotations[0, j]
    assert _angle(mid) == pytest.approx(180, abs=1e-3)
    quarter = binding.sample(0.25).rotations[0, j]
    assert _angle(quarter) == pytest.approx(175, abs=1e-3)


def test_single_frame_clip_is_that_frame_at_any_time(nancy_graph):
    binding = ClipBinding(_clip(30, l_elbow_flexion=[87266]), nancy_graph)
    j = nancy_graph.index("l_elbow")
    angles = _angle(binding.sample(np.array([-1.0, 0.0, 0.5, 9.0]), loop=True).rotations[:, j])
    np.testing.assert_allclose(angles, 50.0, atol=1e-3)


def test_sampled_pose_feeds_forward_kinematics(real_nancy_graph, nancy_body):
    binding = ClipBinding(_clip(30, HumanoidRoot_tr_frontal=[0, 300]), real_nancy_graph)
    world = forward_kinematics(real_nancy_graph, binding.sample(1 / 60))
    p = joint_positions(real_nancy_graph, world)[0]
    np.testing.assert_allclose(p - nancy_body.centers, np.broadcast_to([0, 0, 0.15], p.shape))


def test_report_and_moved_joints_cover_what_the_clip_uses(real_nancy_graph):
    clip = _clip(30, l_elbow_flexion=[0, 1000], l_index2_flexion=[0, 5000],
                 vt6_tilt=[0, -3000])
    binding = ClipBinding(clip, real_nancy_graph)
    assert binding.moved_joints() == ["vl1", "l_elbow"]
    text = binding.report()
    assert "l_elbow <- BAP 38" in text and "folded into vl1: vt6 (BAP 89)" in text
    assert "dropped 1 BAPs (167): no joint on chain l_index" in text


def test_empty_clip_bad_rate_and_bad_values_are_refused(nancy_graph):
    empty = BapClip("3.1", "empty", 30, np.zeros((0, 296), np.int64), np.zeros((0, 296), bool),
                    np.zeros(0, np.int64), 186, source="empty.bap")
    with pytest.raises(SnhcError, match="empty.bap: the animation has no frames"):
        ClipBinding(empty, nancy_graph)
    with pytest.raises(SnhcError, match="frame rate 0"):
        ClipBinding(_clip(0, l_elbow_flexion=[1, 2]), nancy_graph)
    with pytest.raises(ValueError, match="186"):
        pose_from_values(nancy_graph, np.zeros((2, 186)))
