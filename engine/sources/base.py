"""The animation-source interface: what the engine asks of a `.bap` file or a live stream.

A source knows its frame rate and length and, bound to one character's joint graph, gives a
sampler that turns an animation time into a `Pose`. Binding is per graph because the BAP→joint
table (and the fold rule) depends on the body.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

if TYPE_CHECKING:  # the pose layer is only needed for the annotations
    from snhc.engine.pose import JointGraph, Pose


@runtime_checkable
class Sampler(Protocol):
    def sample(self, t: float, loop: bool = False) -> Pose: ...


@runtime_checkable
class AnimationSource(Protocol):
    name: str  # shown on screen: a file name, "camera 0", ...
    fps: float
    duration: float | None  # seconds (frames / fps); None for a live source

    def bind(self, graph: JointGraph) -> Sampler: ...
