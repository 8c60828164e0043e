"""The demo animation: a clean standard file, and on the default avatar a real wave."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from snhc.content.bap import by_name, read_bap
from snhc.tools import make_demo_bap

DEMO = Path(make_demo_bap.__file__).resolve().parent.parent / "content" / "default" / "demo.bap"


@pytest.fixture(scope="module")
def demo():
    return read_bap(DEMO)


def test_demo_is_a_clean_standard_file(demo):
    assert (demo.version, demo.nbaps, demo.fps, demo.num_frames) == ("3.1", 186, 25.0, 200)
    assert 6.0 <= demo.duration <= 10.0
    assert demo.diagnostics == []
    # only changed BAPs are sent and held values fill the rest, so fewer entries than a
    # full record of every moving BAP in every frame
    assert demo.masks.sum() < 0.6 * demo.num_frames * len(demo.moving())
    assert np.array_equal(np.flatnonzero(demo.masks[0]), np.flatnonzero(demo.values[0]))


def test_the_committed_file_is_what_the_tool_builds(demo):
    built = make_demo_bap.build()
    assert np.array_equal(built.values, demo.values)
    assert np.array_equal(built.masks, demo.masks)


def test_signs_follow_the_table(demo):
    deg = np.degrees(demo.si_values())
    col = {n: deg[:, by_name(n).number - 1] for n in (
        "r_shoulder_abduct", "skullbase_torsion", "skullbase_tilt", "r_elbow_flexion")}
    assert col["r_shoulder_abduct"].min() == pytest.approx(-100, abs=0.01)  # right: negative
    assert col["skullbase_torsion"].min() == pytest.approx(-25, abs=0.01)  # toward the right
    assert col["skullbase_tilt"].min() == pytest.approx(-16, abs=0.01)  # a nod is negative
    assert np.allclose(deg[0], deg[-1], atol=0.2)  # it loops without a jump


def test_on_the_default_avatar_the_right_hand_waves_beside_the_head(demo):
    from snhc.content.pack import DEFAULT_PACK, load_pack
    from snhc.engine.pose import ClipBinding, JointGraph, forward_kinematics, joint_positions

    graph = JointGraph.from_body(load_pack(DEFAULT_PACK))
    times = np.arange(0, demo.duration, 0.04)
    world = forward_kinematics(graph, ClipBinding(demo, graph).sample(times))
    pos = joint_positions(graph, world)
    wrist, shoulder, head = (pos[:, graph.index(j)] for j in ("r_wrist", "r_shoulder",
                                                              "skullbase"))
    waving = (times > 1.9) & (times < 3.6)
    assert (wrist[waving, 1] > head[waving, 1]).all()  # the hand is up by the head
    assert (wrist[waving, 0] < shoulder[waving, 0] - 0.05).all()  # on the right (-X) side
    swings = np.diff(np.sign(np.diff(wrist[waving, 0]))) != 0
    assert swings.sum() >= 4  # the hand goes side to side: a wave
    face = world[:, graph.index("skullbase"), :3, :3] @ np.array([0.0, 0.0, 1.0])
    assert (face[waving, 0] < -0.3).all()  # looking toward the waving hand
    nods = face[(times > 4.3) & (times < 6.2), 1]
    assert nods.min() < -0.25 and (np.diff(np.sign(np.diff(nods))) > 0).sum() == 2  # 2 nods
    assert np.allclose(wrist[0], wrist[-1], atol=0.01)  # the arm comes back down
    assert wrist[-1, 1] < shoulder[-1, 1] - 0.4
