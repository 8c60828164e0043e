"""A crowd (engine/crowd.py): spread over the floor, out of step, framed, drawn with levels."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.content.errors import ConfigError
from snhc.content.load import load_body
from snhc.content.pack import DEFAULT_PACK
from snhc.engine import framing
from snhc.engine.crowd import CROWD_SPACING, add_crowd, crowd_places, frame_crowd
from snhc.engine.engine import Engine
from snhc.engine.render.renderer import Renderer
from snhc.engine.scene import Animation, Character, Placement
from snhc.engine.sources.bapfile import BapFileSource

DEMO = DEFAULT_PACK.parent / "demo.bap"
SIZE = (320, 240)


@pytest.fixture(scope="module")
def avatar():
    return load_body(None)


def test_places_are_a_jittered_grid_the_same_on_every_run():
    places = crowd_places(30, 1.8)
    assert np.array_equal(places, crowd_places(30, 1.8))
    xz = places[:, [0, 2], 3]
    gaps = np.linalg.norm(xz[:, None] - xz[None], axis=2) + np.eye(30) * 99
    assert gaps.min() > CROWD_SPACING * 1.8 / 3  # jittered by at most a third of a step
    assert np.allclose(np.linalg.det(places[:, :3, :3]), 1)  # turned, never mirrored
    assert abs(xz.mean(axis=0)).max() < CROWD_SPACING * 1.8


def test_a_crowd_plays_out_of_step_and_loops(ctx, avatar):
    engine = Engine(Renderer(ctx, SIZE))
    source = BapFileSource(DEMO)
    add_crowd(engine, avatar, [(source, 0.0)], 12)
    anims = [a for _, a in engine.world.query(Animation)]
    assert len(anims) == 12 and all(a.loop for a in anims)
    starts = [a.start for a in anims]
    assert starts[0] == 0 and len(set(starts)) == 12 and min(starts) > -source.duration
    assert engine.duration == pytest.approx(source.duration)  # the first one's clip
    assert engine.renderer.lod
    engine.renderer.release()


def test_the_crowd_is_framed_and_drawn_at_its_levels(ctx, avatar):
    engine = Engine(Renderer(ctx, SIZE))
    add_crowd(engine, avatar, [(BapFileSource(DEMO), 0.0)], 30)
    camera = frame_crowd(engine, "front", aspect=SIZE[0] / SIZE[1])
    assert camera.pitch >= np.radians(25)  # looked down on: the rows behind show
    for _, char, place in engine.world.query(Character, Placement):
        corners = framing.box_corners(char.body.bounds())
        px = camera.project((np.c_[corners, np.ones(8)] @ place.matrix.T)[:, :3], SIZE)
        assert (px >= 0).all() and (px <= SIZE).all()
    rgb = engine.render_frame(10)
    stats = engine.renderer.stats
    assert sum(stats.characters) == 30 and stats.culled == 0
    assert stats.characters[0] == 0 and stats.triangles < 30 * 1650  # small: coarse levels
    assert rgb.reshape(-1, 3).std(axis=0).max() > 10
    engine.renderer.release()


@pytest.mark.parametrize("count", [0, 5000])
def test_a_crowd_size_out_of_range_is_refused(avatar, count):
    with pytest.raises(ConfigError, match="a crowd is 1 to"):
        add_crowd(Engine(), avatar, [(BapFileSource(DEMO), 0.0)], count)
