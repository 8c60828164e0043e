"""The engine: a scene of characters and the systems that animate and draw it.

`Engine` owns an ECS `World`. `add_character` binds an animation source to a body's joint graph;
`update(t)` runs animation → skeleton (→ render) at scene time t; `render_frame(k)` is the
deterministic mode (frame k at exactly k / fps, for tests and export). The real-time loop that
a window drives is `snhc.engine.player.Player`.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import numpy as np

from snhc.content.errors import ConfigError, SnhcError
from snhc.engine import framing
from snhc.engine.cache import IdentityCache
from snhc.engine.clock import Clock
from snhc.engine.ecs import Entity, World
from snhc.engine.scene import Animation, CameraView, Character, Light, Placement, Skeleton
from snhc.engine.sources.base import AnimationSource, Sampler, SourceGroup
from snhc.engine.systems import AnimationSystem, RenderSystem, SkeletonSystem

if TYPE_CHECKING:
    from snhc.content.model import Body
    from snhc.engine.pose import JointGraph
    from snhc.engine.render.camera import Camera
    from snhc.engine.render.renderer import Renderer
    from snhc.engine.sources.live import LiveSource

Vec3 = tuple[float, float, float]
VIEWS = ("body", "head")  # what `frame_camera` keeps in view


class Engine(SourceGroup):  # start, close, N and B reach every character's source
    """A scene and its systems. Without a renderer it animates only (benchmarks, tests)."""

    def __init__(self, renderer: Renderer | None = None) -> None:
        self.world = World()
        self.renderer = renderer
        self.world.systems = [AnimationSystem(), SkeletonSystem()]
        if renderer is not None:
            from snhc.engine.render import renderer as rig

            self.world.systems.append(RenderSystem(renderer))
            for direction, color in rig.DEFAULT_LIGHTS:  # key, then fill
                self.add_light(direction, color)
        # Derived once per body (and per source bound to it) and shared by every character
        # using it: one graph and one sampler per (clip, body) is what lets systems batch.
        self._graphs: IdentityCache[Body, JointGraph] = IdentityCache()
        self._samplers: IdentityCache[AnimationSource, IdentityCache[JointGraph, Sampler]] = (
            IdentityCache())
        self._corners: IdentityCache[Body, tuple[np.ndarray, np.ndarray]] = IdentityCache()

    # -- building the scene --------------------------------------------------------------
    def add_character(
        self,
        body: Body,
        source: AnimationSource,
        *,
        start: float = 0.0,
        loop: bool = False,
        placement: Placement | None = None,
        name: str | None = None,
    ) -> Entity:
        """A character playing `source` from scene time `start` on."""
        graph = self.graph_for(body)
        bindings = self._samplers.get(source, lambda _: IdentityCache())
        sampler = bindings.get(graph, source.bind)  # one per (clip, body): sampled as a batch
        return self.world.create(
            Character(name or body.name, body),
            Skeleton(graph),
            Animation(source, sampler, start, loop),
            placement or Placement(),
        )

    def add_lineup(self, body: Body,
                   entries: list[tuple[AnimationSource, float]]) -> list[Entity]:
        """Characters side by side along x (centred on 0), one per (source, start time), spaced
        so that over the whole scene no two reach into each other (arms held out included)."""
        entities = [self.add_character(body, source, start=start) for source, start in entries]
        if len(entities) < 2:
            return entities
        times = self._view_times()
        extents = []
        for entity in entities:
            x = self._posed_points(entity, times)[:, 0]
            extents.append((float(x.min()), float(x.max())))
        spacing = framing.lineup_spacing(extents, body)
        middle = (len(entities) - 1) / 2
        for i, entity in enumerate(entities):
            self.world.add(entity, Placement.at(x=(i - middle) * spacing))
        return entities

    def graph_for(self, body: Body) -> JointGraph:
        """The body's joint graph, built once while the body lives."""
        from snhc.engine.pose import JointGraph

        return self._graphs.get(body, JointGraph.from_body)

    def set_camera(self, camera: Camera) -> Entity:
        for entity, _ in list(self.world.query(CameraView)):
            self.world.destroy(entity)
        return self.world.create(CameraView(camera))

    def add_light(self, direction: Vec3, color: Vec3 = (1.0, 1.0, 1.0)) -> Entity:
        """A directional light (the direction it travels); the first light is the key, which
        casts the shadow. `world.destroy(entity)` takes a light away."""
        dx, dy, dz = direction
        r, g, b = color
        return self.world.create(Light((float(dx), float(dy), float(dz)),
                                       (float(r), float(g), float(b))))

    def lights(self) -> list[tuple[Entity, Light]]:
        return list(self.world.query(Light))

    def frame_camera(self, preset: str = "front", aspect: float = 4 / 3,
                     view: str = "body") -> Camera:
        """A preset camera that keeps every character in view over the whole animation
        (`view_points`), made the scene's camera; `view` "head": the first character's head
        and shoulders instead (`head_view_points`: a live head's close-up)."""
        from snhc.engine.render.camera import Camera

        if view not in VIEWS:
            raise ConfigError(f"view must be one of {', '.join(VIEWS)}, not {view!r}")
        bounds = self.bounds()
        points = self.head_view_points() if view == "head" else self.view_points()
        camera = Camera.preset(preset, framing.box(points), aspect=aspect, points=points)
        self.set_camera(camera)
        if self.renderer is not None:  # the floor goes under every character, not the first
            from snhc.engine.render.renderer import Floor

            self.renderer.floor = Floor.under(bounds)
        return camera

    # -- reading the scene ---------------------------------------------------------------
    def characters(self) -> Iterator[tuple[Entity, Character, Animation]]:
        yield from self.world.query(Character, Animation)

    @property
    def fps(self) -> float:
        """The scene plays at its first character's frame rate (the .bap file's)."""
        for _, _, anim in self.characters():
            return float(anim.source.fps)
        raise SnhcError("the scene has no characters")

    @property
    def duration(self) -> float | None:
        """Seconds until the last character's clip ends; None if any source is live."""
        ends = []
        for _, _, anim in self.characters():
            if anim.source.duration is None:
                return None
            ends.append(anim.start + anim.source.duration)
        return max(ends) if ends else None

    @property
    def frames(self) -> int | None:
        d = self.duration
        return None if d is None else max(1, math.ceil(d * self.fps - 1e-6))

    def bounds(self) -> np.ndarray:
        """(2, 3) box around every character's rest pose, in the scene frame."""
        boxes = []
        for _, char, place in self.world.query(Character, Placement):
            corners = framing.box_corners(char.body.bounds())
            moved = np.c_[corners, np.ones(8)] @ place.as_matrix().T
            boxes.append(moved[:, :3])
        if not boxes:
            raise SnhcError("the scene has no characters")
        return framing.box(np.concatenate(boxes))

    def view_points(self, samples: int = framing.VIEW_SAMPLES) -> np.ndarray:
        """(K, 3) scene points a camera should keep in view to show the whole animation.

        For clips: every character's geometry at up to `samples` evenly spaced frames of the
        scene (every frame of a shorter one; N characters share them, but get at least
        `MIN_VIEW_SAMPLES` each), each joint's vertices standing in as the 8 corners of their
        box. A live scene: `framing.live_view_points` of the rest box.
        """
        if self.duration is None:
            return framing.live_view_points(self.bounds())
        entities = [entity for entity, _ in self.world.query(Character)]
        # a crowd shares the budget (its box is set by its outer members, with the margin)
        times = self._view_times(max(samples // len(entities), framing.MIN_VIEW_SAMPLES))
        return np.concatenate([self._posed_points(entity, times) for entity in entities])

    def head_view_points(self) -> np.ndarray:
        """(8, 3) scene points of a head-and-shoulders view of the first character
        (`framing.head_view_points`, placed)."""
        for _, char, place in self.world.query(Character, Placement):
            points = framing.head_view_points(char.body)
            return (np.c_[points, np.ones(len(points))] @ place.as_matrix().T)[:, :3]
        raise SnhcError("the scene has no characters")

    def _view_times(self, samples: int = framing.VIEW_SAMPLES) -> np.ndarray:
        return framing.view_times(self.frames or 1, self.fps, samples)

    def _posed_points(self, entity: Entity, times: np.ndarray) -> np.ndarray:
        char = self.world.get(entity, Character)
        corners = self._corners.get(char.body, framing.joint_box_corners)
        return framing.posed_corners(corners, self.world.get(entity, Skeleton),
                                     self.world.get(entity, Animation),
                                     self.world.get(entity, Placement), times)

    def report(self) -> list[str]:
        """What each body does with the BAPs it lacks joints for (the pose layer's fold rule):
        a clip reports only the BAPs it uses, a live stream the whole table."""
        bindings: dict[int, Animation] = {}  # id of a sampler alive in the scene -> its user
        for _, _, anim in self.characters():
            bindings.setdefault(id(anim.sampler), anim)
        return [f"{anim.source.name}: {anim.sampler.report()}" for anim in bindings.values()]

    def make_clock(self, **kw: Any) -> Clock:
        """The scene's playback clock (at the scene's rate and length), kept in the world as the
        component of a scene entity so that any system can read where playback is."""
        for entity, _ in list(self.world.query(Clock)):
            self.world.destroy(entity)
        clock = Clock(self.fps, self.frames, **kw)
        self.world.create(clock)
        return clock

    @property
    def clock(self) -> Clock | None:
        return self.world.single(Clock)

    @property
    def camera(self) -> Camera | None:
        view = self.world.single(CameraView)
        return None if view is None else view.camera

    # -- running -------------------------------------------------------------------------
    def update(self, t: float) -> None:
        """Animate (and draw, with a renderer) the scene at scene time t."""
        self.world.update(t)

    def render_frame(self, k: int) -> np.ndarray:
        """Deterministic mode: frame k at exactly k / fps, as (H, W, 3) uint8."""
        if self.renderer is None:
            raise RuntimeError("render_frame needs an engine with a renderer")
        self.update(k / self.fps)
        return self.renderer.read_rgb()

    def sources(self) -> list[AnimationSource]:
        """Each distinct source once, in the order characters were added."""
        found: dict[int, AnimationSource] = {}  # the scene holds them: ids stay theirs
        for _, _, anim in self.characters():
            found.setdefault(id(anim.source), anim.source)
        return list(found.values())

    def live_source(self) -> LiveSource | None:
        """The scene's first live stream (a character's source, or a layer of its mixer)."""
        from snhc.engine.mixer import Mixer
        from snhc.engine.sources.live import LiveSource

        for source in self.sources():
            for s in [source, *(source.sources() if isinstance(source, Mixer) else [])]:
                if isinstance(s, LiveSource):
                    return s
        return None

    def mark(self, stage: str) -> None:
        """The live frames this frame showed passed `stage` ("drawn", "swapped", "vmc"): each
        sampler that reads a live stream records it (engine/latency.py; nothing unless a
        source's `latency` log is on)."""
        for _, _, anim in self.characters():
            mark = getattr(anim.sampler, "mark", None)
            if mark is not None:
                mark(stage)

    def status(self) -> str:
        """The sources' own status, for the status line ('' when none says anything)."""
        return "  ".join(text for source in self.sources() if (text := source.status))
