"""The readback ring: frames read through pixel buffers are the bytes `read_rgb` gives."""

from __future__ import annotations

import numpy as np
import pytest
from boxbodies import box_humanoid, rest_palettes, rotation_about

from snhc.engine.render.camera import Camera
from snhc.engine.render.readback import Readback
from snhc.engine.render.renderer import Renderer

SIZE = (160, 120)


def posed(body, degrees: float) -> np.ndarray:
    palettes = rest_palettes(body)
    lift = rotation_about(body.joints[body.joint_index("l_shoulder")].center, "z", degrees)
    palettes[0, body.joint_index("l_shoulder")] = lift
    palettes[0, body.joint_index("l_elbow")] = lift
    return palettes


@pytest.mark.parametrize(("samples", "depth"), [(0, 1), (0, 3), (4, 2)])
def test_each_frame_leaves_the_ring_as_read_rgb_reads_it(ctx, samples, depth):
    body = box_humanoid()
    renderer = Renderer(ctx, SIZE, samples=samples)
    mesh = renderer.add_body(body)
    camera = Camera.preset("front", body.bounds(), SIZE[0] / SIZE[1])
    ring = Readback(renderer, depth)
    got = []
    for k in range(7):  # every frame different: the arm goes up 15 degrees a frame
        renderer.render([(mesh, posed(body, 15 * k))], camera)
        out = ring.push(k)  # no waiting: the next frame is drawn while this one is copied
        assert len(out) == (1 if k >= depth else 0)  # nothing leaves until the ring is full
        got += out
    got += ring.drain()
    ring.release()
    expected = []  # the same frames again, each read the synchronous way
    for k in range(7):
        renderer.render([(mesh, posed(body, 15 * k))], camera)
        expected.append(renderer.read_rgb())
    renderer.release()
    assert [tag for tag, _ in got] == list(range(7))
    assert len({e.tobytes() for e in expected}) == 7
    for (_, rgb), want in zip(got, expected, strict=True):
        assert rgb.dtype == np.uint8 and rgb.shape == (SIZE[1], SIZE[0], 3)
        assert np.array_equal(rgb, want)


def test_a_ring_refuses_a_renderer_that_changed_size(ctx):
    renderer = Renderer(ctx, SIZE)
    ring = Readback(renderer, 2)
    renderer.resize((80, 60))
    with pytest.raises(ValueError, match="the ring"):
        ring.push(0)
    ring.release()
    renderer.release()
    with pytest.raises(ValueError, match="at least one"):
        Readback(renderer, 0)
