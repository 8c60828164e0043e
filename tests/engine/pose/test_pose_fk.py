"""Forward kinematics: identity at rest, exact joint positions, units, folding, many characters."""

import numpy as np
import pytest

from snhc.content.bap import by_name
from snhc.engine.pose import (
    JointGraph,
    forward_kinematics,
    joint_positions,
    pose_from_values,
    rest_pose,
    skinning_matrices,
)
from snhc.engine.pose.quat import from_axis_angle, multiply, to_matrix


def _values(**degrees: float) -> np.ndarray:
    """(296,) SI values from BAP names in degrees (mm for the HumanoidRoot_tr_* BAPs)."""
    si = np.zeros(296)
    for name, v in degrees.items():
        bap = by_name(name)
        si[bap.number - 1] = v * 1e-3 if bap.kind == "translation" else np.radians(v)
    return si


def _reference_world(graph: JointGraph, pose) -> np.ndarray:
    """One joint at a time, parent first, by recursion: the slow obvious definition."""
    count, joints = pose.rotations.shape[:2]
    out = np.zeros((count, joints, 4, 4))

    def world(n: int, j: int) -> np.ndarray:
        c = graph.centers[j]
        local = np.eye(4)
        local[:3, :3] = to_matrix(pose.rotations[n, j])
        local[:3, 3] = c - local[:3, :3] @ c
        parent = int(graph.parents[j])
        if parent < 0:
            shift = np.eye(4)
            shift[:3, 3] = pose.translation[n]
            return shift @ local
        return world(n, parent) @ local

    for n in range(count):
        for j in range(joints):
            out[n, j] = world(n, j)
    return out


def test_rest_pose_gives_identity_world_and_skinning(hanim_body, nancy_body):
    for body in (hanim_body, nancy_body):
        graph = JointGraph.from_body(body)
        world = forward_kinematics(graph, rest_pose(graph, 2))
        assert world.shape == (2, len(body.joints), 4, 4)
        np.testing.assert_allclose(world, np.broadcast_to(np.eye(4), world.shape), atol=1e-12)
        palette = skinning_matrices(graph, world)
        assert palette.dtype == np.float32 and palette.flags.c_contiguous
        # zero BAP values are the rest pose too
        zero = forward_kinematics(graph, pose_from_values(graph, np.zeros(296)))
        np.testing.assert_allclose(zero[0], world[0], atol=1e-12)


def test_elbow_flexion_swings_the_wrist_forward_about_the_elbow(hanim_body):
    graph = JointGraph.from_body(hanim_body)
    world = forward_kinematics(graph, pose_from_values(graph, _values(l_elbow_flexion=90)))
    p = joint_positions(graph, world)[0]
    elbow, wrist = hanim_body.centers[[graph.index("l_elbow"), graph.index("l_wrist")]]
    forearm = wrist - elbow  # (0.001, -0.2694, 0.0099) at rest
    # +90 deg about -X: (x, y, z) -> (x, z, -y) relative to the elbow
    expected = elbow + np.array([forearm[0], forearm[2], -forearm[1]])
    np.testing.assert_allclose(p[graph.index("l_wrist")], expected, atol=1e-12)
    assert p[graph.index("l_wrist")][2] - elbow[2] > 0.25  # the forearm points forward (+Z)
    # the joints above the elbow and the elbow itself stay where they were
    for name in ("l_shoulder", "l_elbow", "r_wrist", "skullbase"):
        np.testing.assert_allclose(p[graph.index(name)], hanim_body.centers[graph.index(name)])


def test_root_translation_is_millimetres_in_model_units(make_body):
    body = make_body("hanim", metres_per_unit=0.01)  # a model in centimetres
    graph = JointGraph.from_body(body)
    si = _values(HumanoidRoot_tr_vertical=100, HumanoidRoot_tr_lateral=-20,
                 HumanoidRoot_tr_frontal=5)
    pose = pose_from_values(graph, si)
    p = joint_positions(graph, forward_kinematics(graph, pose))[0]
    np.testing.assert_allclose(p - body.centers, np.broadcast_to([-2.0, 10.0, 0.5], p.shape),
                               atol=1e-9)


def test_body_turn_turns_everything_about_the_root(hanim_body):
    graph = JointGraph.from_body(hanim_body)
    pose = pose_from_values(graph, _values(HumanoidRoot_rt_body_turn=90))
    world = forward_kinematics(graph, pose)
    p = joint_positions(graph, world)[0]
    root = hanim_body.centers[graph.index("HumanoidRoot")]
    rel = hanim_body.centers - root
    # +90 deg about +Y: the humanoid's left (+X) turns to the back (-Z)
    np.testing.assert_allclose(p - root, np.stack([rel[:, 2], rel[:, 1], -rel[:, 0]], 1),
                               atol=1e-12)


def test_vectorised_fk_matches_the_recursive_definition(make_body):
    rng = np.random.default_rng(7)
    for body in (make_body("hanim", shuffle=3), make_body("nancy", shuffle=5)):
        graph = JointGraph.from_body(body)
        pose = rest_pose(graph, 3)
        q = rng.normal(size=pose.rotations.shape)
        pose.rotations[:] = q / np.linalg.norm(q, axis=-1, keepdims=True)
        pose.translation[:] = rng.normal(size=(3, 3))
        np.testing.assert_allclose(forward_kinematics(graph, pose), _reference_world(graph, pose),
                                   atol=1e-12)


def test_many_characters_equal_one_at_a_time(nancy_body):
    graph = JointGraph.from_body(nancy_body)
    rng = np.random.default_rng(1)
    si = np.zeros((5, 296))
    si[:, :186] = rng.uniform(-0.5, 0.5, size=(5, 186))
    si[:, 180:183] = rng.uniform(-0.1, 0.1, size=(5, 3))
    together = forward_kinematics(graph, pose_from_values(graph, si))
    for n in range(5):
        alone = forward_kinematics(graph, pose_from_values(graph, si[n]))
        np.testing.assert_allclose(together[n], alone[0], atol=1e-12)


def test_folded_spine_gives_the_head_the_full_skeletons_orientation(hanim_body, nancy_body):
    """Folding keeps the product of rotations along the chain, so what hangs below the target
    ends up turned exactly as on the full skeleton; only the pivots differ."""
    si = _values(vl5_tilt=-10, vl3_roll=4, vt12_tilt=-8, vt6_torsion=12, vc7_tilt=5, vc2_roll=-6,
                 vc4_tilt=-20, skullbase_torsion=15, sacroiliac_tilt=3)
    full, nancy = JointGraph.from_body(hanim_body), JointGraph.from_body(nancy_body)
    head_full = forward_kinematics(full, pose_from_values(full, si))[0, full.index("skullbase")]
    head_nancy = forward_kinematics(nancy, pose_from_values(nancy, si))[0, nancy.index("skullbase")]
    np.testing.assert_allclose(head_nancy[:3, :3], head_full[:3, :3], atol=1e-12)
    # and it is not trivially the identity
    assert np.degrees(np.arccos((np.trace(head_full[:3, :3]) - 1) / 2)) > 20


def test_joint_rotation_order_is_the_documented_product():
    """order "zxy" means R = Rz·Rx·Ry with each factor about the BAP's signed axis."""
    from snhc.content.model import Body, Joint

    body = Body("one", [Joint("l_shoulder", -1, np.zeros(3))], [], [])
    si = _values(l_shoulder_abduct=30, l_shoulder_flexion=50, l_shoulder_twisting=-70)
    for order in ("zxy", "zyx", "xyz"):
        graph = JointGraph.from_body(body, order=order)
        q = pose_from_values(graph, si).rotations[0, 0]
        factor = {
            "z": from_axis_angle(np.array([0, 0, 1.0]), np.radians(30)),
            "x": from_axis_angle(np.array([-1.0, 0, 0]), np.radians(50)),
            "y": from_axis_angle(np.array([0, -1.0, 0]), np.radians(-70)),
        }
        expected = multiply(multiply(factor[order[0]], factor[order[1]]), factor[order[2]])
        np.testing.assert_allclose(to_matrix(q), to_matrix(expected), atol=1e-12)


# EPFL curious.bap frame 79 (philippedax/vreng@93ec3365 data/bap/curious.bap; not in
# ../shared/data), file values in 1e-5 rad: a lean forward to look at something.
CURIOUS_79 = {"sacroiliac_tilt": 53911, "l_hip_flexion": 30570, "l_hip_abduct": 5576,
              "l_hip_twisting": -37799, "l_knee_flexion": -39521, "l_ankle_flexion": 11876,
              "vc4_tilt": -47094, "HumanoidRoot_rt_body_tilt": -53911}


def test_body_tilt_leans_forward_over_planted_legs(hanim_body, nancy_body):
    """rt_body_tilt = -sacroiliac_tilt: the trunk leans 30.9 deg forward and the right leg,
    which no BAP of its own moves, stays where it stood (with Visage's +X axis the right ankle
    would rise 0.35 m: the body would lie tilted in the air)."""
    si = np.zeros(296)
    for name, value in CURIOUS_79.items():
        si[by_name(name).number - 1] = value * 1e-5
    for body in (hanim_body, nancy_body):
        graph = JointGraph.from_body(body)
        world = forward_kinematics(graph, pose_from_values(graph, si))
        moved = joint_positions(graph, world)[0] - graph.centers
        # the right leg is not turned at all; it only shifts because the pelvis pivots about
        # the sacroiliac centre and the body about the root centre (8 cm on Nancy)
        assert np.allclose(world[0, graph.index("r_hip"), :3, :3], np.eye(3), atol=1e-9)
        ankle = moved[graph.index("r_ankle")]
        assert abs(ankle[1]) < 0.02 and np.linalg.norm(ankle) < 0.1, ankle.round(3)
        head = moved[graph.index("skullbase")]
        assert head[2] > 0.3 and head[1] < -0.05  # forward and down
        up = world[0, graph.index("vl1"), :3, :3] @ [0.0, 1.0, 0.0]
        assert np.degrees(np.arctan2(up[2], up[1])) == pytest.approx(30.9, abs=0.1)
