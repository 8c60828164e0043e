"""A crowd: many characters of one body spread over the floor, each at its own point of its clip.

    engine = Engine(Renderer(ctx, (640, 480)))
    add_crowd(engine, body, [(source, 0.0)], 100)      # the renderer's levels of detail on
    frame_crowd(engine, "three-quarter", aspect=4 / 3)

The characters stand on a square grid, `CROWD_SPACING` body heights apart, each moved by up to
a third of that and turned by up to `CROWD_TURN` from facing +Z, the same on every run (a
seeded generator). Character i plays entry i % len(entries) and loops it, starting its clip at
its own phase (the first one at 0), so the crowd never moves in step and no one stands frozen
at the end. The crowd turns the renderer's levels of detail on (docs/rendering.md): each
character is drawn at the detail its size on screen needs.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from snhc.engine import framing
from snhc.engine.scene import Placement

if TYPE_CHECKING:
    from snhc.content.model import Body
    from snhc.engine.ecs import Entity
    from snhc.engine.engine import Engine
    from snhc.engine.render.camera import Camera
    from snhc.engine.sources.base import AnimationSource

CROWD_SPACING = 0.75  # grid step, in body heights
CROWD_TURN = math.radians(35.0)  # the most a character turns away from facing +Z
CROWD_PITCH = math.radians(25.0)  # the least a crowd is looked down on (rows behind show)
MAX_CROWD = 4096  # characters: the palette texture's rows on common GL drivers


def crowd_places(count: int, height: float, seed: int = 0) -> np.ndarray:
    """(count, 4, 4) placements: a jittered square grid centred on the origin, `height`
    (the body's) setting the spacing, each character turned about +Y."""
    rng = np.random.default_rng(seed)
    side = math.ceil(math.sqrt(count))
    step = CROWD_SPACING * height
    k = np.arange(count)
    grid = np.stack([k % side - (side - 1) / 2, k // side - (side - 1) / 2], axis=1) * step
    xz = grid + rng.uniform(-step / 3, step / 3, size=(count, 2))
    yaw = rng.uniform(-CROWD_TURN, CROWD_TURN, size=count)
    places = np.tile(np.eye(4), (count, 1, 1))
    c, s = np.cos(yaw), np.sin(yaw)
    places[:, 0, 0], places[:, 0, 2], places[:, 2, 0], places[:, 2, 2] = c, s, -s, c
    places[:, 0, 3], places[:, 2, 3] = xz[:, 0], xz[:, 1]
    return places


def add_crowd(engine: Engine, body: Body, entries: list[tuple[AnimationSource, float]],
              count: int, seed: int = 0) -> list[Entity]:
    """`count` characters of `body` over the floor, playing `entries` ((source, start)) in
    turn, looping, each from its own phase; the renderer's levels of detail are turned on."""
    from snhc.content.errors import ConfigError

    if not 1 <= count <= MAX_CROWD:
        raise ConfigError(f"a crowd is 1 to {MAX_CROWD} characters, not {count}")
    if not entries:
        raise ConfigError("a crowd needs at least one clip")
    if engine.renderer is not None:
        engine.renderer.lod = True  # before the meshes are made: they get their levels
    lo, hi = body.bounds()
    places = crowd_places(count, float(hi[1] - lo[1]) or 1.0, seed)
    phases = np.random.default_rng(seed + 1).uniform(0.0, 1.0, size=count)
    phases[0] = 0.0
    entities = []
    for i in range(count):
        source, start = entries[i % len(entries)]
        phase = phases[i] * (source.duration or 0.0)
        entities.append(engine.add_character(body, source, start=start - phase, loop=True,
                                             placement=Placement(places[i])))
    return entities


def frame_crowd(engine: Engine, preset: str = "three-quarter",
                aspect: float = 4 / 3) -> Camera:
    """The scene's camera for a crowd: the preset's direction, looking down at least
    `CROWD_PITCH`, close enough that every character's box (its rest box grown for raised
    arms, as for a live source) is in view; the floor under all of them."""
    from snhc.engine.render.camera import PRESETS, Camera, check_camera
    from snhc.engine.render.renderer import FLOOR_EXTENT, FLOOR_TILE, Floor
    from snhc.engine.scene import Character

    yaw, pitch = PRESETS[check_camera(preset)]
    points = []
    for _, char, place in engine.world.query(Character, Placement):
        corners = framing.live_view_points(char.body.bounds())
        points.append((np.c_[corners, np.ones(8)] @ place.as_matrix().T)[:, :3])
    every = np.concatenate(points)
    camera = Camera(target=every.mean(axis=0), distance=1.0, yaw=yaw,
                    pitch=max(pitch, CROWD_PITCH), aspect=aspect)
    camera.frame(framing.box(every), points=every)
    engine.set_camera(camera)
    if engine.renderer is not None:  # solid under the whole crowd, fading only beyond it
        lo, hi = engine.bounds()
        height = float(hi[1] - lo[1]) or 1.0
        reach = float(np.linalg.norm((hi - lo)[[0, 2]])) / 2
        engine.renderer.floor = Floor(
            y=float(lo[1]), center=(float(lo[0] + hi[0]) / 2, float(lo[2] + hi[2]) / 2),
            extent=max(FLOOR_EXTENT * height, 4 * reach), tile=FLOOR_TILE * height)
    return camera
