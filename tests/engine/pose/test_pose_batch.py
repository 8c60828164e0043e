"""The batched pose path (PoseBatch, PosePlan) gives the reference path's numbers (ClipBinding
.sample / pose_from_values → forward_kinematics → skinning_matrices) on real clips and bodies."""

from __future__ import annotations

import os

import numpy as np
import pytest

from snhc.content.bap import NUM_BAPS, read_bap
from snhc.content.model import Body
from snhc.engine.pose import (
    ClipBinding,
    JointGraph,
    forward_kinematics,
    joint_positions,
    pose_from_values,
    skinning_matrices,
    transform_points,
)
from snhc.engine.pose.batch import PoseBatch
from snhc.engine.pose.quat import from_axis_angle, to_matrix

# the EPFL 1998 samples and VREng's: a head nod, a whole-body gesture, arm swings, a somersault
CLIPS = ("epfl_1998/applause.bap", "epfl_1998/bof.bap", "epfl_1998/sad.bap",
         "epfl_1998/welcome.bap", "vreng_head/yes.bap", "vreng_head/bof.bap",
         "vreng_2020/rambras.bap", "vreng_2020/galipette.bap")
VRENG_UNIT = ("vreng_2020/rambras.bap", "vreng_2020/galipette.bap")  # read_bap says so
BODIES = ("avatar", "vrml/nancy_3name3d_v1.2b.wrl", "vrml/freewrl_hanim/joe_1.1.wrl",
          "vrml/freewrl_hanim/SphereMan_1.1.wrl")
WORLD_TOL = 1e-9  # metres: float64 against float64, summed in another order
PALETTE_TOL = 1e-6  # float32 palettes: at most a rounding step apart


def _body(kind: str, converted) -> Body:
    if kind == "avatar":
        from snhc.content.pack import DEFAULT_PACK, load_pack

        if not DEFAULT_PACK.exists() and os.environ.get("CI") != "true":
            pytest.skip(f"default avatar pack not built yet: {DEFAULT_PACK}")
        return load_pack(DEFAULT_PACK)
    return converted(kind).body


@pytest.fixture(scope="module", params=BODIES)
def graph(request) -> JointGraph:
    return JointGraph.from_body(_body(request.param, request.getfixturevalue("converted")))


def _clip(data_file, name: str):
    return read_bap(data_file(f"bap/{name}"), unit="vreng" if name in VRENG_UNIT else "standard")


def _times(binding: ClipBinding, count: int) -> np.ndarray:
    """Before the start, every fraction of a frame, past the end: all the sampling rules."""
    rng = np.random.default_rng(count)
    return rng.uniform(-0.2, 1.4 * binding.duration, count)


def _reference(graph: JointGraph, pose) -> tuple[np.ndarray, np.ndarray]:
    world = forward_kinematics(graph, pose)
    return world, skinning_matrices(graph, world)


def _assert_matches(batch: PoseBatch, world: np.ndarray, palettes: np.ndarray) -> None:
    np.testing.assert_allclose(batch.palettes, palettes, rtol=0, atol=PALETTE_TOL)
    for i in range(batch.count):
        np.testing.assert_allclose(batch.body_world(i), world[i], rtol=0, atol=WORLD_TOL)


@pytest.mark.parametrize("name", CLIPS)
@pytest.mark.parametrize("loop", [False, True])
def test_sampling_a_crowd_matches_the_reference(graph, data_file, name, loop):
    binding = ClipBinding(_clip(data_file, name), graph)
    for count, kept in ((1, True), (23, True), (23, False)):
        times = _times(binding, count)
        batch = PoseBatch(graph, count, binding.turning)
        if not kept:  # as for a clip too long to keep its pair table: pairs per sample
            batch.PAIR_TABLE = 0
        batch.sample([(binding, times, loop)])
        batch.solve()
        _assert_matches(batch, *_reference(graph, binding.sample(times, loop=loop)))


def test_several_clips_share_one_slerp(graph, data_file):
    bindings = [ClipBinding(_clip(data_file, name), graph) for name in CLIPS[:4]]
    turning = np.logical_or.reduce([b.turning for b in bindings])
    counts = (5, 1, 9, 3)
    batch = PoseBatch(graph, sum(counts), turning)
    groups = [(b, _times(b, n), i % 2 == 0) for i, (b, n) in enumerate(zip(bindings, counts,
                                                                             strict=True))]
    batch.sample(groups)
    batch.solve()
    row = 0
    for binding, times, loop in groups:
        world, palettes = _reference(graph, binding.sample(times, loop=loop))
        rows = slice(row, row + len(times))
        np.testing.assert_allclose(batch.palettes[rows], palettes, rtol=0, atol=PALETTE_TOL)
        for i, w in enumerate(world):
            np.testing.assert_allclose(batch.body_world(row + i), w, rtol=0, atol=WORLD_TOL)
        row = rows.stop


@pytest.mark.parametrize("name", CLIPS[:4])
def test_values_to_pose_matches_pose_from_values(graph, data_file, name):
    clip = _clip(data_file, name)
    si = clip.si_values()
    for plan in ("the clip's joints", "every joint a BAP can turn"):
        turning = ClipBinding(clip, graph).turning if plan.startswith("the") else graph.turnable
        batch = PoseBatch(graph, len(si), turning)
        batch.set_values(si)
        batch.solve()
        _assert_matches(batch, *_reference(graph, pose_from_values(graph, si)))
    few = PoseBatch(graph, 3, graph.turnable)  # FEW rows or fewer: the reference way
    few.set_values(si[:3])
    few.solve()
    _assert_matches(few, *_reference(graph, pose_from_values(graph, si[:3])))


@pytest.mark.parametrize("reach", [np.pi, 3 * np.pi])
def test_values_any_angle_match_pose_from_values(graph, reach):
    # turns within ±π take the polynomial cos and sin (the ends included), wider ones numpy's
    rng = np.random.default_rng(7)
    si = rng.uniform(-reach, reach, (40, NUM_BAPS))
    si[0], si[1] = reach, -reach
    si[:, 180:183] = rng.uniform(-1.0, 1.0, (40, 3))  # BAPs 181-183 are translations (m)
    batch = PoseBatch(graph, len(si), graph.turnable)
    batch.set_values(si)
    batch.solve()
    _assert_matches(batch, *_reference(graph, pose_from_values(graph, si)))


def test_a_placement_moves_the_palettes_not_the_body_frame(data_file, graph):
    binding = ClipBinding(_clip(data_file, "epfl_1998/applause.bap"), graph)
    times = _times(binding, 6)
    world, _ = _reference(graph, binding.sample(times, loop=True))
    turn = from_axis_angle(np.array([0.0, 1.0, 0.0]), np.linspace(0.0, 3.0, 6))
    placement = np.tile(np.eye(4), (6, 1, 1))
    placement[:, :3, :3] = to_matrix(turn)
    placement[:, :3, 3] = np.c_[np.arange(6.0), np.zeros(6), -0.5 * np.arange(6.0)]
    batch = PoseBatch(graph, 6, binding.turning)
    batch.placement = placement
    batch.sample([(binding, times, True)])
    batch.solve()
    np.testing.assert_allclose(batch.palettes, placement[:, None] @ world, atol=PALETTE_TOL)
    for i in range(6):
        np.testing.assert_allclose(batch.body_world(i), world[i], atol=WORLD_TOL)


def test_a_body_in_centimetres(make_body, data_file):
    graph = JointGraph.from_body(make_body("hanim", metres_per_unit=0.01, shuffle=3))
    binding = ClipBinding(_clip(data_file, "epfl_1998/bof.bap"), graph)
    times = _times(binding, 11)
    world, palettes = _reference(graph, binding.sample(times, loop=True))
    batch = PoseBatch(graph, 11, binding.turning)
    batch.sample([(binding, times, True)])
    batch.solve()
    np.testing.assert_allclose(batch.palettes, palettes, rtol=1e-6, atol=1e-4)  # 1 µm
    for i in range(11):
        np.testing.assert_allclose(batch.body_world(i), world[i], atol=1e-7)


def test_the_plan_computes_the_turning_joints_and_copies_the_rest(hanim_body, data_file):
    graph = JointGraph.from_body(hanim_body)
    binding = ClipBinding(_clip(data_file, "epfl_1998/applause.bap"), graph)
    plan = graph.plan(binding.turning)
    assert set(plan.joints) == set(np.flatnonzero(binding.turning)) | set(graph.roots)
    assert plan.size == 35 and len(plan.levels) == 7  # of 89 joints in 27 levels
    assert graph.plan(binding.turning) is plan  # kept per graph
    for j, row in enumerate(plan.rows):  # a still joint has its nearest computed ancestor's row
        k = j
        while k not in plan.joints:
            k = graph.parents[k]
        assert plan.joints[row] == k
    for level in plan.levels:  # parents come from earlier rows
        parents = np.arange(plan.size)[level.parents]
        assert len(parents) == level.stop - level.start and parents.max() < level.start
    assert any(isinstance(level.parents, slice) for level in plan.levels)  # chains: no copy


def _t_posed(graph: JointGraph) -> tuple[JointGraph, np.ndarray, np.ndarray]:
    """The same skeleton with its left arm raised to the side (a T-pose arm): centres turned by
    Q = Rz(+90°) about the left shoulder, and the rest offset Q⁻¹ on every arm joint."""
    shoulder = graph.index("l_shoulder")
    arm = np.zeros(len(graph.names), dtype=bool)
    arm[shoulder] = True
    for level in graph.levels[1:]:
        arm[level] |= arm[graph.parents[level]]
    raise_q = from_axis_angle(np.array([0.0, 0.0, 1.0]), np.pi / 2)
    centers = graph.centers.copy()
    pivot = centers[shoulder]
    centers[arm] = pivot + (centers[arm] - pivot) @ to_matrix(raise_q).T
    rest = np.tile([1.0, 0.0, 0.0, 0.0], (len(graph.names), 1))
    rest[arm] = raise_q * [1.0, -1.0, -1.0, -1.0]
    tposed = JointGraph(list(graph.names), graph.parents, centers, name="t-posed", rest=rest)
    return tposed, arm, to_matrix(raise_q)


def test_rest_offsets_put_a_t_pose_arm_where_the_default_pose_puts_it(hanim_body, data_file):
    """BAPs are relative to H-Anim's default pose: on a body whose arm rests raised, the rest
    offsets must make every joint (and every point bound to the raised arm) land where it lands
    on the default skeleton, in the reference path and the batched one alike."""
    graph = JointGraph.from_body(hanim_body)
    tposed, arm, raise_m = _t_posed(graph)
    clip = _clip(data_file, "epfl_1998/applause.bap")
    default = ClipBinding(clip, graph)
    times = _times(default, 9)
    world = forward_kinematics(graph, default.sample(times, loop=True))
    binding = ClipBinding(clip, tposed)
    assert binding.turning[arm].all()  # the offsets turn the whole arm, even where BAPs don't
    t_world = forward_kinematics(tposed, binding.sample(times, loop=True))
    np.testing.assert_allclose(joint_positions(tposed, t_world), joint_positions(graph, world),
                               atol=1e-12)
    wrist = graph.index("l_wrist")
    hand = graph.centers[wrist] + np.array([[0.0, -0.08, 0.0], [0.02, -0.05, 0.03]])
    pivot = graph.centers[graph.index("l_shoulder")]
    raised = pivot + (hand - pivot) @ raise_m.T  # the same points on the raised arm
    np.testing.assert_allclose(transform_points(t_world, wrist, raised),
                               transform_points(world, wrist, hand), atol=1e-12)
    batch = PoseBatch(tposed, 9, binding.turning)
    batch.sample([(binding, times, True)])
    batch.solve()
    for i in range(9):
        np.testing.assert_allclose(batch.body_world(i), t_world[i], atol=WORLD_TOL)
    values = PoseBatch(tposed, len(clip.values), tposed.turnable)
    values.set_values(clip.si_values())
    values.solve()
    reference = forward_kinematics(tposed, pose_from_values(tposed, clip.si_values()))
    for i in (0, 20, 49):
        np.testing.assert_allclose(values.body_world(i), reference[i], atol=WORLD_TOL)


def test_rest_offsets_must_be_unit_quaternions(hanim_body):
    graph = JointGraph.from_body(hanim_body)
    with pytest.raises(Exception, match="unit quaternions"):
        JointGraph.from_body(hanim_body, rest=np.zeros((len(graph.names), 4)))
    with pytest.raises(Exception, match="shape"):
        JointGraph.from_body(hanim_body, rest=np.ones((3, 4)))
