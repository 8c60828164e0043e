"""The systems that run over a scene each frame, in order: animation, skeleton, render.

Animation and skeleton work is batched per joint graph: every character of one body is a row
of one `PoseBatch` (engine/pose/batch.py), so a thousand dancers cost a few dozen numpy calls
per depth level of the skeleton, not a thousand of anything. The characters that play one clip
binding are consecutive rows, and all the clips of a graph are slerped in one go.

The grouping (which rows, which sampler, looping or not) is worked out when the scene changes
(`World.version`: a component added, replaced or removed) and kept while it does not; start
times and placements are read every frame, so changing `Animation.start` or a
`Placement.matrix` in place takes effect at once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from snhc.engine.cache import IdentityCache
from snhc.engine.ecs import World
from snhc.engine.pose import ClipBinding
from snhc.engine.pose.batch import PoseBatch
from snhc.engine.scene import Animation, CameraView, Character, Light, Placement, Skeleton
from snhc.engine.sources.base import Sampler, ValueSampler

if TYPE_CHECKING:
    from snhc.content.model import Body
    from snhc.engine.pose import JointGraph
    from snhc.engine.render.renderer import MeshHandle, Renderer

# Grouping below keys by id() only while the scene holds every object (one world version).


@dataclass
class _Group:
    """The characters (consecutive rows from `start`) that play one sampler the same way."""

    sampler: Sampler
    loop: bool
    start: int
    animations: list[Animation]

    def times(self, t: float) -> np.ndarray:
        """Each character's clip time at scene time t (held at 0 before its start)."""
        return np.maximum(t - np.array([a.start for a in self.animations], dtype=float), 0.0)


class _Crowd:
    """Every animated character of one joint graph: one batch, clip groups first."""

    def __init__(self, graph: JointGraph, members: list[tuple[Animation, Skeleton]]) -> None:
        by_sampler: dict[tuple[int, bool], list[tuple[Animation, Skeleton]]] = {}
        for anim, skel in members:
            by_sampler.setdefault((id(anim.sampler), anim.loop), []).append((anim, skel))
        lists = sorted(by_sampler.values(),
                       key=lambda m: not isinstance(m[0][0].sampler, ClipBinding))  # clips first
        turning = np.zeros(len(graph.names), dtype=bool)
        for group in lists:
            turning |= _turning(group[0][0].sampler, graph)
        self.batch = PoseBatch(graph, len(members), turning)
        self.clips: list[tuple[ClipBinding, _Group]] = []
        self.mixed: list[tuple[ValueSampler, _Group]] = []  # BAP values, posed by the batch
        self.others: list[_Group] = []
        row = 0
        for group in lists:
            anim = group[0][0]
            entry = _Group(anim.sampler, anim.loop, row, [a for a, _ in group])
            if isinstance(anim.sampler, ClipBinding):
                self.clips.append((anim.sampler, entry))
            elif isinstance(anim.sampler, ValueSampler):
                self.mixed.append((anim.sampler, entry))
            else:
                self.others.append(entry)
            for _, skel in group:
                skel.batch, skel.index = self.batch, row
                row += 1

    def sample(self, t: float) -> None:
        self.batch.sample([(binding, g.times(t), g.loop) for binding, g in self.clips])
        for sampler, g in self.mixed:  # a mixer's values, one row per character
            rows = slice(g.start, g.start + len(g.animations))
            self.batch.set_values(sampler.values(g.times(t), loop=g.loop), rows)
        for g in self.others:  # a live sampler has one pose for everyone: it broadcasts
            pose = g.sampler.sample(g.times(t), loop=g.loop)
            self.batch.set_pose(slice(g.start, g.start + len(g.animations)), pose)


def _turning(sampler: Sampler, graph: JointGraph) -> np.ndarray:
    """The joints a sampler may turn: its own `turning` if it says, else all of them."""
    turning = getattr(sampler, "turning", None)
    return np.ones(len(graph.names), dtype=bool) if turning is None else turning


class AnimationSystem:
    """Samples every character's source at its own clip time into its graph's batch."""

    def __init__(self) -> None:
        self._version = -1
        self._crowds: list[_Crowd] = []

    def update(self, world: World, t: float) -> None:
        if world.version != self._version:
            by_graph: dict[int, tuple[JointGraph, list[tuple[Animation, Skeleton]]]] = {}
            for _, anim, skel in world.query(Animation, Skeleton):
                by_graph.setdefault(id(skel.graph), (skel.graph, []))[1].append((anim, skel))
            self._crowds = [_Crowd(graph, members) for graph, members in by_graph.values()]
            self._version = world.version
        for crowd in self._crowds:
            crowd.sample(t)


class SkeletonSystem:
    """Forward kinematics and skinning palettes for every batch, placements at the roots."""

    def __init__(self) -> None:
        self._version = -1
        self._batches: list[tuple[PoseBatch, list[Placement | None], np.ndarray]] = []

    def update(self, world: World, t: float) -> None:
        if world.version != self._version:
            places: dict[int, tuple[PoseBatch, list[Placement | None], np.ndarray]] = {}
            for entity, skel in world.query(Skeleton):
                if skel.batch is not None:
                    batch = skel.batch
                    rows = places.setdefault(id(batch), (batch, [None] * batch.count,
                                                         np.empty((batch.count, 4, 4))))[1]
                    if world.has(entity, Placement):
                        rows[skel.index] = world.get(entity, Placement)
            self._batches = list(places.values())
            self._version = world.version
        for batch, rows, matrices in self._batches:
            batch.placement = _placements(rows, matrices)
            batch.solve()


_EYE = np.eye(4)


def _placements(rows: list[Placement | None], out: np.ndarray) -> np.ndarray | None:
    """The rows' body → scene matrices in `out` (N, 4, 4), or None when all are the identity."""
    matrices = [None if p is None else p.matrix for p in rows]
    if all(m is None for m in matrices):
        return None
    np.concatenate([_EYE if m is None else m for m in matrices], out=out.reshape(-1, 4))
    return out


class RenderSystem:
    """Draws every character: one item per mesh, with one palette per character using it."""

    def __init__(self, renderer: Renderer) -> None:
        self.renderer = renderer
        # one GPU mesh per body object, shared by its characters (the renderer owns the mesh)
        self._meshes: IdentityCache[Body, MeshHandle] = IdentityCache()

    def mesh_for(self, char: Character) -> MeshHandle:
        if char.mesh is None:
            char.mesh = self._meshes.get(char.body, self.renderer.add_body)
        return char.mesh

    def update(self, world: World, t: float) -> None:
        view = world.single(CameraView)
        if view is None:
            raise RuntimeError("the scene has no camera")
        groups: dict[int, tuple[MeshHandle, list[np.ndarray]]] = {}
        for _, char, skel in world.query(Character, Skeleton):
            mesh = self.mesh_for(char)
            if skel.palette is not None:
                groups.setdefault(id(mesh), (mesh, []))[1].append(skel.palette)
        items = [(mesh, np.stack(palettes)) for mesh, palettes in groups.values()]
        # The scene's lights, in creation order (the first is the key); none: ambient only.
        self.renderer.set_lights([(light.direction, light.color)
                                  for _, light in world.query(Light)])
        self.renderer.render(items, view.camera)
