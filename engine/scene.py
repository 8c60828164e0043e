"""The components of a scene: characters, their animation and skeleton, the camera and lights.

A character entity holds `Character` (the content pack's body and its GPU mesh), `Skeleton`
(the joint graph and this frame's matrices), `Animation` (source, sampler, start time) and
`Placement` (where it stands). The camera and each light are entities of their own.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from snhc.content.model import Body
    from snhc.engine.pose import JointGraph
    from snhc.engine.pose.batch import PoseBatch
    from snhc.engine.render.camera import Camera
    from snhc.engine.render.renderer import MeshHandle
    from snhc.engine.sources.base import AnimationSource, Sampler


@dataclass
class Character:
    name: str
    body: Body
    mesh: MeshHandle | None = None  # the renderer's mesh once uploaded (one per body object)


@dataclass
class Animation:
    source: AnimationSource
    sampler: Sampler  # the source bound to this character's joint graph
    start: float = 0.0  # scene time, seconds, at which the clip's frame 0 plays
    loop: bool = False  # loop the clip on its own (else hold its first/last frame)

    def local_time(self, t: float) -> float:
        """Clip time at scene time t (held at 0 before the start)."""
        return max(t - self.start, 0.0)


@dataclass
class Skeleton:
    """The joint graph and, once the systems ran, this character's row `index` of the batch
    that posed every character of its graph this frame."""

    graph: JointGraph
    batch: PoseBatch | None = None
    index: int = 0

    @property
    def palette(self) -> np.ndarray | None:
        """(J, 4, 4) float32 skinning matrices, scene frame (a view into the batch)."""
        return None if self.batch is None else self.batch.palettes[self.index]

    @property
    def world(self) -> np.ndarray | None:
        """(J, 4, 4) float64 joint transforms, body frame (worked out when asked)."""
        return None if self.batch is None else self.batch.body_world(self.index)


@dataclass
class Placement:
    """Where a character stands in the scene: a (4, 4) body-frame → scene-frame matrix.

    None means the identity (the body frame is the scene frame), which costs nothing per frame.
    """

    matrix: np.ndarray | None = None

    @classmethod
    def at(cls, x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Placement:
        m = np.eye(4)
        m[:3, 3] = (x, y, z)
        return cls(m)

    @property
    def is_identity(self) -> bool:
        return self.matrix is None

    def as_matrix(self) -> np.ndarray:
        return np.eye(4) if self.matrix is None else np.asarray(self.matrix, dtype=np.float64)


@dataclass
class CameraView:
    camera: Camera


@dataclass
class Light:
    direction: tuple[float, float, float]  # the way the light travels, scene frame
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
