"""A clip as one glTF animation: the local rotation of every joint that moves, as quaternions at
the clip's frame times (LINEAR, which glTF defines as slerp, as the player samples), and the
root translation.

glTF node j carries the rest translation c_j − c_parent and the rotation R_j, so its world
matrix is G_j = W_j · T(c_j), where W_j = W_parent · T(c_j) R_j T(−c_j) is snhc's FK
(docs/pose.md): the node's origin is the posed joint centre, and with the inverse bind matrix
T(−c_j) the skinning matrix G_j · T(−c_j) is W_j, exactly what the player skins with.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from snhc.content.bap import UNIT_SI, BapClip
from snhc.engine.gltf.buffer import BufferBuilder
from snhc.engine.pose import JointGraph, pose_from_values

CHUNK = 1024  # frames posed at once: bounds memory on long clips and paces the progress bar


def pose_frames(clip: BapClip, graph: JointGraph,
                progress: Callable[[int], None] | None = None) -> Iterator[tuple[np.ndarray,
                                                                                 np.ndarray]]:
    """(rotations (n, J, 4) w-first, root translation (n, 3) model units) for successive runs of
    the clip's frames; `progress(n)` after each run."""
    for start in range(0, clip.num_frames, CHUNK):
        pose = pose_from_values(graph, clip.values[start:start + CHUNK] * UNIT_SI)
        yield pose.rotations, pose.translation
        if progress is not None:
            progress(len(pose.translation))


def continuous(rotations: np.ndarray) -> np.ndarray:
    """Flip quaternion signs along the frames (axis 0) so each is within 90° of the one before:
    q and −q are one rotation, and slerp between neighbours then takes the short way, as the
    player's sampling does."""
    dots = np.sum(rotations[1:] * rotations[:-1], axis=-1)
    signs = np.cumprod(np.where(dots < 0.0, -1.0, 1.0), axis=0)
    out = rotations.copy()
    out[1:] *= signs[..., None]
    return out


def add_animation(buffer: BufferBuilder, clip: BapClip, graph: JointGraph, scale: float,
                  progress: Callable[[int], None] | None = None) -> dict[str, Any]:
    """One animation over nodes 0..J-1 (the joints in body order); arrays go into `buffer`."""
    blocks, moves = [], []
    moving = np.zeros(len(graph.names), dtype=bool)  # joints that leave the identity
    for rotations, translation in pose_frames(clip, graph, progress):
        moving |= np.abs(rotations[..., 0]).min(axis=0) < 1.0 - 1e-12
        blocks.append(rotations.astype(np.float32))  # what the file stores; long clips stay small
        moves.append(translation)
    rotations = continuous(np.concatenate(blocks))  # (F, J, 4)
    translation = np.concatenate(moves)  # (F, 3)
    channels = Channels(buffer, clip)
    for root in graph.roots:
        # the root node's translation is its rest centre plus the BAP translation, in metres
        channels.add(int(root), "translation", (graph.centers[root] + translation) * scale)
    for joint in np.flatnonzero(moving):
        channels.add_rotation(int(joint), rotations[:, joint].astype(np.float64))
    return channels.animation(clip.name or "clip")


class Channels:
    """One glTF animation being built: a LINEAR sampler and a channel per (node, path), all at
    the clip's frame times; the arrays go into `buffer`."""

    def __init__(self, buffer: BufferBuilder, clip: BapClip) -> None:
        self.buffer = buffer
        self.times = buffer.add((np.arange(clip.num_frames) / clip.fps).astype(np.float32),
                                bounds=True)
        self.samplers: list[dict[str, Any]] = []
        self.channels: list[dict[str, Any]] = []

    def add(self, node: int, path: str, values: np.ndarray) -> None:
        self.samplers.append({"input": self.times, "interpolation": "LINEAR",
                              "output": self.buffer.add(values.astype(np.float32))})
        self.channels.append({"sampler": len(self.samplers) - 1,
                              "target": {"node": node, "path": path}})

    def add_rotation(self, node: int, wxyz: np.ndarray) -> None:
        """(F, 4) w-first quaternions, stored as glTF's unit x, y, z, w."""
        xyzw = wxyz[:, [1, 2, 3, 0]]
        self.add(node, "rotation", xyzw / np.linalg.norm(xyzw, axis=1, keepdims=True))

    def animation(self, name: str) -> dict[str, Any]:
        return {"name": name, "samplers": self.samplers, "channels": self.channels}
