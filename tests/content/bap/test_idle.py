"""The idle animation: a clean standard file that leaves the head alone, loops without a seam,
and on the default avatar breathes and shifts its weight with the feet planted."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from snhc.content.bap import read_bap
from snhc.tools import make_idle_bap

IDLE = Path(make_idle_bap.__file__).resolve().parent.parent / "content" / "default" / "idle.bap"


@pytest.fixture(scope="module")
def idle():
    return read_bap(IDLE)


def test_idle_is_a_clean_standard_file_without_head_baps(idle):
    assert (idle.version, idle.nbaps, idle.fps, idle.num_frames) == ("3.1", 186, 25.0, 200)
    assert idle.diagnostics == []
    assert not idle.masks[:, 47:50].any() and not idle.values[:, 47:50].any()
    assert np.array_equal(np.flatnonzero(idle.masks.any(axis=0)),
                          np.flatnonzero(idle.masks[0]))  # every channel it owns set at once


def test_the_committed_file_is_what_the_tool_builds(idle):
    built = make_idle_bap.build()
    assert np.array_equal(built.values, idle.values) and np.array_equal(built.masks, idle.masks)


def test_it_loops_without_a_seam():
    period = make_idle_bap.SECONDS
    t = np.array([0.0, 1 / make_idle_bap.FPS])
    start, after_end = make_idle_bap.curves(t), make_idle_bap.curves(t + period)
    for name in start:
        np.testing.assert_allclose(after_end[name], start[name], atol=1e-9, err_msg=name)


def test_on_the_default_avatar_it_breathes_and_shifts_its_weight_on_planted_feet(idle):
    from snhc.content.pack import DEFAULT_PACK, load_pack
    from snhc.engine.pose import ClipBinding, JointGraph, forward_kinematics, joint_positions

    body = load_pack(DEFAULT_PACK)
    graph = JointGraph.from_body(body)
    times = np.arange(0, idle.duration, 0.04)
    pos = joint_positions(graph, forward_kinematics(graph, ClipBinding(idle, graph).sample(
        times, loop=True))) * body.metres_per_unit * 1000  # mm
    at = {j: pos[:, graph.index(j)] for j in ("l_ankle", "r_ankle", "HumanoidRoot",
                                               "l_shoulder", "r_shoulder")}
    for foot in ("l_ankle", "r_ankle"):  # planted: the heel lifts a few mm at most
        spread = at[foot].max(axis=0) - at[foot].min(axis=0)
        assert spread[0] < 2 and spread[2] < 2 and spread[1] < 6, (foot, spread)
    pelvis = at["HumanoidRoot"][:, 0]
    assert pelvis.max() > 15 and pelvis.min() < -15  # the weight goes to each leg in turn
    assert times[pelvis.argmax()] == pytest.approx(2.0, abs=0.3)  # left leg (whole mm:
    assert times[pelvis.argmin()] == pytest.approx(6.0, abs=0.3)  # BAPs 181-183 are mm)
    shoulders = (at["l_shoulder"][:, 1] + at["r_shoulder"][:, 1]) / 2
    assert shoulders.max() - shoulders.min() > 4  # the shoulders rise with a breath (mm)
    rising = np.diff(shoulders) > 0
    assert (np.diff(rising.astype(int)) == 1).sum() + rising[0] == 2  # two breaths
