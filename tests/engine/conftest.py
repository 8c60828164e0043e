"""Fixtures of the engine's tests: the reference path a batched scene is checked against."""

from __future__ import annotations

from collections.abc import Callable, Iterable

import numpy as np
import pytest

from snhc.engine.engine import Engine
from snhc.engine.pose import forward_kinematics, skinning_matrices
from snhc.engine.scene import Animation, Placement, Skeleton


def _alone(engine: Engine, entity: int, t: float) -> tuple[np.ndarray, np.ndarray]:
    """One character through the reference path: its sampler, FK, palette, placement."""
    anim = engine.world.get(entity, Animation)
    skel = engine.world.get(entity, Skeleton)
    place = engine.world.get(entity, Placement)
    pose = anim.sampler.sample(np.array([anim.local_time(t)]), loop=anim.loop)
    world = forward_kinematics(skel.graph, pose)[0]
    return world, (place.as_matrix() @ skinning_matrices(skel.graph, world[None])[0])


def _each_as_alone(engine: Engine, entities: Iterable[int], times: Iterable[float]) -> None:
    """At each time, every character's palette and world matrices as it alone would have
    them (palettes are float32: 1e-5; world matrices float64: 1e-9)."""
    for t in times:
        engine.update(t)
        for e in entities:
            world, palette = _alone(engine, e, t)
            skel = engine.world.get(e, Skeleton)
            np.testing.assert_allclose(skel.palette, palette, rtol=0, atol=1e-5)
            np.testing.assert_allclose(skel.world, world, rtol=0, atol=1e-9)


@pytest.fixture
def alone() -> Callable[[Engine, int, float], tuple[np.ndarray, np.ndarray]]:
    """(engine, entity, t) -> (world, palette) of that character through the reference path."""
    return _alone


@pytest.fixture
def each_as_alone() -> Callable[[Engine, Iterable[int], Iterable[float]], None]:
    """(engine, entities, times): updates the engine at each time and checks every character
    against the reference path."""
    return _each_as_alone
