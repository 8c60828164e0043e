"""The systems that run over a scene each frame, in order: animation, skeleton, render.

Both animation and skeleton work is batched: characters that share a sampler (one clip bound
to one body) are sampled in one call with an array of times, and characters that share a
joint graph go through forward kinematics in one call. A thousand dancers cost a few numpy
calls, not a thousand.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from snhc.engine.cache import IdentityCache
from snhc.engine.ecs import World
from snhc.engine.pose import Pose, forward_kinematics, skinning_matrices
from snhc.engine.scene import Animation, CameraView, Character, Light, Placement, Skeleton
from snhc.engine.sources.base import Sampler

if TYPE_CHECKING:
    from snhc.content.model import Body
    from snhc.engine.render.renderer import MeshHandle, Renderer

# Grouping below keys by id() only within one update, while the scene holds every object.


class AnimationSystem:
    """Samples every character's source at its own clip time (interpolating between frames)."""

    def update(self, world: World, t: float) -> None:
        groups: dict[tuple[int, bool], tuple[Sampler, list[Skeleton], list[float]]] = {}
        for _, anim, skel in world.query(Animation, Skeleton):
            key = (id(anim.sampler), anim.loop)
            group = groups.setdefault(key, (anim.sampler, [], []))
            group[1].append(skel)
            group[2].append(anim.local_time(t))
        for (_, loop), (sampler, skels, times) in groups.items():
            pose = sampler.sample(np.asarray(times), loop=loop)
            single = pose.count != len(skels)  # a live sampler has one pose for everyone
            for i, skel in enumerate(skels):
                skel.pose, skel.index = pose, 0 if single else i


class SkeletonSystem:
    """Forward kinematics and skinning palettes per joint graph, then each placement."""

    def update(self, world: World, t: float) -> None:
        groups: dict[int, list[tuple[Skeleton, Pose, Placement]]] = {}
        for _, skel, place in world.query(Skeleton, Placement):
            if skel.pose is not None:
                groups.setdefault(id(skel.graph), []).append((skel, skel.pose, place))
        for members in groups.values():
            skels = [s for s, _, _ in members]
            graph = skels[0].graph
            pose = _whole_batch(skels, [p for _, p, _ in members])
            if pose is None:
                rows = [(p, s.index) for s, p, _ in members]
                pose = Pose(np.stack([p.rotations[i] for p, i in rows]),
                            np.stack([p.translation[i] for p, i in rows]))
            world_m = forward_kinematics(graph, pose)
            palettes = skinning_matrices(graph, world_m)
            if not all(place.is_identity for _, _, place in members):
                placements = np.stack([place.as_matrix() for _, _, place in members])
                palettes = (placements[:, None] @ palettes).astype(np.float32)
            for i, skel in enumerate(skels):
                skel.world, skel.palette = world_m[i], palettes[i]


def _whole_batch(skels: list[Skeleton], poses: list[Pose]) -> Pose | None:
    """The one sampled batch that is exactly these skeletons in order, if there is one."""
    pose = poses[0]
    if pose.count != len(skels):
        return None
    if all(p is pose and s.index == i for i, (s, p) in enumerate(zip(skels, poses, strict=True))):
        return pose
    return None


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
