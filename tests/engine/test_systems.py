"""The animation and skeleton systems: a scene of many characters, batched per joint graph, shows
each character exactly as the reference path shows it alone; the grouping follows the scene."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.content.model import Body
from snhc.engine.engine import Engine
from snhc.engine.scene import Placement, Skeleton
from snhc.engine.sources.bapfile import BapFileSource
from snhc.engine.sources.live import LiveSource


@pytest.fixture(scope="module")
def avatar() -> Body:
    from snhc.content.pack import DEFAULT_PACK, load_pack

    return load_pack(DEFAULT_PACK)


@pytest.fixture(scope="module")
def nancy(converted) -> Body:
    return converted("vrml/nancy_3name3d_v1.2b.wrl").body


def test_a_mixed_crowd_shows_each_character_as_the_reference_path(avatar, nancy, data_file,
                                                                   each_as_alone):
    """Two bodies, three clips (looping or not, their own start times), a live stream, and
    placements: every palette and world matrix as each character alone would have it."""
    clips = [BapFileSource(data_file(f"bap/epfl_1998/{n}.bap"))
             for n in ("applause", "bof", "welcome")]
    live = LiveSource(fps=25.0, name="stream")
    values, mask = np.zeros(296, dtype=np.int64), np.zeros(296, dtype=bool)
    values[[47, 23, 180]], mask[[47, 23, 180]] = (17453, -30000, 250), True  # head, arm, lift
    live.push(0, values, mask)
    engine = Engine()
    rng = np.random.default_rng(7)
    ids = []
    for i in range(40):
        body = nancy if i % 5 == 4 else avatar
        source = live if i % 9 == 8 else clips[i % 3]
        place = None if i % 4 == 0 else Placement.at(x=float(i), z=-0.3 * i)
        ids.append(engine.add_character(body, source, start=float(rng.uniform(-0.5, 2.0)),
                                        loop=i % 2 == 0, placement=place))
    each_as_alone(engine, ids, (0.0, 0.77, 3.3))
    # one batch per body, rows in groups: the 40 characters are two batches, not 40
    batches = {id(engine.world.get(e, Skeleton).batch) for e in ids}
    assert len(batches) == 2


def test_the_grouping_follows_the_scene(avatar, data_file, alone):
    applause = BapFileSource(data_file("bap/epfl_1998/applause.bap"))
    engine = Engine()
    a = engine.add_character(avatar, applause)
    engine.update(0.5)
    first = engine.world.get(a, Skeleton).batch
    engine.update(0.6)
    assert engine.world.get(a, Skeleton).batch is first  # kept while the scene stays the same
    b = engine.add_character(avatar, applause, start=0.25, placement=Placement.at(x=2.0))
    engine.update(0.6)
    sa, sb = engine.world.get(a, Skeleton), engine.world.get(b, Skeleton)
    assert sa.batch is sb.batch is not first and sb.batch.count == 2
    np.testing.assert_allclose(sb.palette, alone(engine, b, 0.6)[1], atol=1e-5)
    # a placement changed in place counts from the next frame, with no regrouping
    engine.world.get(b, Placement).matrix[:3, 3] = (-1.0, 0.0, 4.0)
    engine.update(0.6)
    assert engine.world.get(b, Skeleton).batch is sb.batch
    np.testing.assert_allclose(sb.palette, alone(engine, b, 0.6)[1], atol=1e-5)
    engine.world.destroy(a)
    engine.update(0.7)
    assert sb.batch.count == 1 and sb.index == 0
    np.testing.assert_allclose(sb.palette, alone(engine, b, 0.7)[1], atol=1e-5)
