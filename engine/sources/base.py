"""The animation-source contract: what the engine asks of a `.bap` file or a live stream.

A source knows its frame rate and length and, bound to one character's joint graph, gives a
`Sampler` that turns clip times into a `Pose`. Binding is per graph because the BAP→joint
table (and the fold rule) depends on the body. Every source derives from `AnimationSource`:
the engine calls `start()` before playback, `close()` after it and `recalibrate()` when the
user asks for a neutral pose (the N key); the base class makes all three no-ops, so a source
overrides only what it needs. Plugins of the `snhc.sources` entry-point group must derive
from it (`snhc.engine.sources.source_class` checks).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

if TYPE_CHECKING:  # the pose layer is only needed for the annotations
    from snhc.content.diagnostics import Diagnostic
    from snhc.engine.pose import JointGraph, Pose

Times = npt.NDArray[np.floating]  # (N,) clip times in seconds


@runtime_checkable
class Sampler(Protocol):
    """One source bound to one joint graph."""

    def sample(self, t: Times, loop: bool = False) -> Pose:
        """The poses at clip times `t` (N,): a Pose of N rows, or of one row that holds for
        every time (a live stream has only a present). `loop` wraps times past the end."""
        ...

    def report(self) -> str:
        """One line: which BAPs drive which joints of this body, which are folded or dropped."""
        ...


@runtime_checkable
class ValueSampler(Sampler, Protocol):
    """A sampler that gives BAP values rather than poses (a mixer of layers): the engine's
    batch poses the values of every character that shares it at once (`PoseBatch.set_values`)."""

    def values(self, t: Times, loop: bool = False) -> npt.NDArray[np.floating]:
        """(N, 296) BAP values in SI units (radians; metres for 181-183) at clip times t."""
        ...


class AnimationSource(ABC):
    """Base class of every animation source (file, live stream, plugin)."""

    name: str  # shown on screen: a file name, "camera 0", ...
    fps: float
    duration: float | None  # seconds (frames / fps); None for a live source
    diagnostics: tuple[Diagnostic, ...] = ()  # what opening it found (a file's warnings)

    @abstractmethod
    def bind(self, graph: JointGraph) -> Sampler:
        """A sampler of this source for the body whose joint graph is `graph`."""

    def start(self) -> None:  # noqa: B027 (a hook: a no-op unless overridden)
        """Begin producing (a live source starts its thread). Nothing to do by default."""

    def close(self) -> None:  # noqa: B027 (a hook: a no-op unless overridden)
        """Stop producing and release devices. Nothing to do by default."""

    def recalibrate(self) -> None:  # noqa: B027 (a hook: a no-op unless overridden)
        """Take the coming frames as the neutral pose (a tracker). Nothing to do by default."""

    def relearn(self) -> None:  # noqa: B027 (a hook: a no-op unless overridden)
        """Learn the scene again (a tracker's empty background: the B key). Nothing by default."""

    @property
    def status(self) -> str:
        """What the source needs or sees, for the status line ('' for nothing): the tracker's
        'learning the empty scene: step out of view - 3 s', 'person found', ..."""
        return ""


class SourceGroup:
    """Something that holds sources (a scene, a mixer's layers) and passes the source hooks on
    to each of them once: start, close, recalibrate (N), relearn (B)."""

    def sources(self) -> list[AnimationSource]:
        raise NotImplementedError

    def start(self) -> None:
        """Start every source (a live source starts its producer here)."""
        for source in self.sources():
            source.start()

    def close(self) -> None:
        for source in self.sources():
            source.close()

    def recalibrate(self) -> None:
        """Ask every source for a neutral pose (the live tracker takes the next frames)."""
        for source in self.sources():
            source.recalibrate()

    def relearn(self) -> None:
        """Ask every source to learn its scene again (the live tracker's empty background)."""
        for source in self.sources():
            source.relearn()
