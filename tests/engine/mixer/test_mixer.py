"""The mixer: each channel from the highest layer that sets it, weights onto what lies below,
crossfades, sequences with and without a seam; in the engine, batched like any clip."""

from __future__ import annotations

import numpy as np
import pytest
from livehead import push_head

from snhc.content.bap import UNIT_SI
from snhc.content.errors import ConfigError
from snhc.engine.engine import Engine
from snhc.engine.mixer import Mixer, layered, sequence
from snhc.engine.pose import ClipBinding
from snhc.engine.scene import Placement, Skeleton


@pytest.fixture(scope="module")
def avatar():
    from snhc.content.pack import DEFAULT_PACK, load_pack

    return load_pack(DEFAULT_PACK)


def _si(source, frames):
    return source.clip.values[frames] * UNIT_SI


def test_one_clip_at_full_weight_is_the_clip(clip, avatar):
    applause = clip("applause")
    mixer = Mixer()
    mixer.layer().play(applause)
    k = np.arange(59)
    np.testing.assert_allclose(mixer.values(k / 30), _si(applause, k), atol=1e-15)
    # and poses as the plain clip does at its frames
    from snhc.engine.pose import JointGraph

    graph = JointGraph.from_body(avatar)
    plain = ClipBinding(applause.clip, graph).sample(k / 30)
    mixed = mixer.bind(graph).sample(k / 30)
    np.testing.assert_allclose(np.abs(np.sum(plain.rotations * mixed.rotations, axis=-1)), 1.0,
                               atol=1e-12)


def test_each_channel_comes_from_the_highest_layer_that_sets_it(clip, idle, head):
    """The live head over the idle over applause: the head's channels are the stream's, the
    idle's its own, applause's the rest; a channel none sets stays at rest."""
    applause = clip("applause")
    mixer = Mixer()
    mixer.layer("arms").play(applause, loop=True)
    mixer.layer("idle").play(idle, loop=True)
    mixer.layer("head").play(head)
    t = np.array([0.4, 1.2])
    before = mixer.values(t)
    assert not before[:, 47:50].any()  # nothing pushed yet: no layer sets the head
    push_head(head, 3000, -4000, 500)
    v = mixer.values(t)
    np.testing.assert_allclose(v[:, 47:50], [[0.03, -0.04, 0.005]] * 2)
    idle_sets, applause_sets = idle.clip.masks.any(0), applause.clip.masks.any(0)
    idle_v = idle.clip.values[[10, 30]] * UNIT_SI  # 25 fps: frames 10 and 30 exactly
    np.testing.assert_allclose(v[:, idle_sets], idle_v[:, idle_sets], atol=1e-15)
    only_applause = applause_sets & ~idle_sets
    assert only_applause.sum() > 20
    np.testing.assert_allclose(v[:, only_applause], _si(applause, [12, 36])[:, only_applause],
                               atol=1e-15)
    neither = ~(applause_sets | idle_sets)
    neither[47:50] = False
    assert not v[:, neither].any()


def test_a_layer_at_half_weight_is_half_way_to_the_layers_below(clip):
    applause, sad = clip("applause"), clip("sad")
    mixer = Mixer()
    mixer.layer().play(applause)
    top = mixer.layer(weight=0.5)
    top.play(sad)
    k = np.arange(0, 59, 7)
    v = mixer.values(k / 30)
    both = sad.clip.masks.any(0)
    expect = _si(applause, k)
    expect[:, both] = 0.5 * expect[:, both] + 0.5 * _si(sad, k)[:, both]
    np.testing.assert_allclose(v, expect, atol=1e-15)


def test_a_crossfade_blends_the_clips_and_ends_in_the_second(clip):
    applause, sad = clip("applause"), clip("sad")
    mixer = sequence([applause, sad], 0.5)
    b = mixer.actions()[1]
    assert mixer.duration == pytest.approx(59 / 30 - 0.5 + 194 / 30)
    mid = b.start + 0.25  # half way through the fade
    v = mixer.values(np.array([mid]))[0]
    a_now = mixer.actions()[0].track.values(np.array([mid]), False, np.arange(296))[0]
    s_now = b.track.values(np.array([0.25]), False, np.arange(296))[0]
    a_sets, s_sets = applause.clip.masks.any(0), sad.clip.masks.any(0)
    both, only_a = a_sets & s_sets, a_sets & ~s_sets
    np.testing.assert_allclose(v[both], 0.5 * a_now[both] + 0.5 * s_now[both], atol=1e-12)
    np.testing.assert_allclose(v[only_a], 0.5 * a_now[only_a], atol=1e-12)  # half to rest
    after = np.array([b.start + 0.5, b.start + 2.0])
    np.testing.assert_allclose(mixer.values(after), b.track.values(after - b.start, False,
                                                                   np.arange(296)), atol=1e-15)


def test_a_looping_sequence_has_no_seam(clip):
    applause, sad = clip("applause"), clip("sad")
    mixer = sequence([applause, sad], 0.4, loop=True)
    period = mixer.duration
    assert period == pytest.approx(59 / 30 + 194 / 30 - 2 * 0.4)
    eps = 1e-6
    np.testing.assert_allclose(mixer.values(np.array([period - eps]), loop=True),
                               mixer.values(np.array([0.0]), loop=True), atol=1e-4)
    # looping is periodic, and within a cycle the motion is as smooth as the clips
    t = np.linspace(0, 2 * period, 2001)
    v = mixer.values(t, loop=True)
    np.testing.assert_allclose(v[:1000], v[1000:2000], atol=1e-9)
    step = np.abs(np.diff(v, axis=0)).max()
    clip_step = max(np.abs(np.diff(s.clip.values * UNIT_SI, axis=0)).max() * (t[1] / (1 / 30))
                    for s in (applause, sad))
    assert step <= 1.5 * clip_step


def test_a_sequence_refuses_a_crossfade_longer_than_half_a_clip_and_a_live_stream(clip, head):
    with pytest.raises(ConfigError, match=r"a crossfade of 1 s is more than half of "
                                          r"applause.bap \(1.96667 s\)"):
        sequence([clip("applause"), clip("sad")], 1.0)
    with pytest.raises(ConfigError, match="live stream has no end"):
        sequence([clip("applause"), head], 0.5)


def test_in_the_engine_a_crowd_of_mixers_is_one_batch_posed_as_the_reference_path(
        clip, idle, head, avatar, each_as_alone):
    """Mixers, plain clips and a live stream on one body: one batch whose plan is the union
    of what the layers turn, every palette as the reference path gives it alone."""
    applause, sad = clip("applause"), clip("sad")
    live_over_idle = layered(idle, head)
    crossfade = sequence([applause, sad], 0.5, loop=True)
    push_head(head, 5000, 9000, -3000)
    engine = Engine()
    ids = []
    for i in range(12):
        source = (live_over_idle, crossfade, applause, head)[i % 4]
        ids.append(engine.add_character(avatar, source, start=0.3 * i, loop=i % 3 == 0,
                                        placement=Placement.at(x=float(i))))
    each_as_alone(engine, ids, (0.0, 1.7, 4.1))
    batch = engine.world.get(ids[0], Skeleton).batch
    assert all(engine.world.get(e, Skeleton).batch is batch for e in ids)


def test_the_plan_computes_only_what_the_layers_turn(idle, head, avatar):
    engine = Engine()
    e = engine.add_character(avatar, layered(idle, head))
    engine.update(0.0)
    plan = engine.world.get(e, Skeleton).batch.plan
    names = {engine.world.get(e, Skeleton).graph.names[j] for j in plan.joints}
    assert {"skullbase", "l_hip", "r_knee", "vt6", "l_sternoclavicular"} <= names
    assert plan.size < 25 and "l_wrist" not in names  # of the avatar's 89 joints


def test_the_mixer_passes_the_source_hooks_on_and_says_what_it_is(idle, head):
    calls = []
    head.start = lambda: calls.append("start")  # type: ignore[method-assign]
    head.recalibrate = lambda: calls.append("neutral")  # type: ignore[method-assign]
    mixer = layered(idle, head)
    mixer.start()
    mixer.recalibrate()
    assert calls == ["start", "neutral"]
    assert mixer.name == "head over idle.bap" and mixer.duration is None and mixer.fps == 30
    assert sequence([idle]).duration == pytest.approx(8.0)


def test_a_walk_under_a_live_head_loops_on_the_spot(data_file, idle, head):
    """`snhc track --play --body-clip cmu_walk.bvh`: the walk went 3.1 m towards the camera in
    each 2.9 s loop, out of the live view (framed on the body at rest) and back at each wrap.
    Under the head it walks on the spot; the idle's sway, which ends where it starts, stays."""
    from snhc.engine.sources import open_source

    walk = open_source(data_file("bvh/cmu_walk.bvh"))
    assert np.ptp(walk.clip.values[:, 182]) > 3000  # mm, frontal: the file walks away
    times = np.linspace(0.0, 2 * walk.duration, 200)
    mixed = layered(walk, head).values(times)
    assert np.ptp(mixed[:, 181:183], axis=0).max() < 0.15  # metres: the steps' sway only
    plain = Mixer()
    plain.layer().play(walk, loop=True)
    others = np.r_[0:181, 183:296]  # every other channel as the file has it
    np.testing.assert_array_equal(mixed[:, others], plain.values(times)[:, others])
    assert walk.clip.values[-1, 182] > 3000  # the source itself is left as it was
    sway = layered(idle, head).values(times)[:, 181]
    assert np.ptp(sway) > 0.03  # the weight shift, 18 mm each way
