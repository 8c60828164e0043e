"""The mixer: layers of actions, mixed per BAP channel into one animation source.

The rule, per channel c and time t, layers from the bottom (the rest pose, all zeros) up:

    acc = Σ wₐ·vₐ,   wsum = Σ wₐ     over the layer's actions a that set c (wₐ: its weight)
    v   = acc / wsum                  if wsum >= 1 (the layer covers c)
    v   = acc + (1 − wsum)·v_below    if wsum < 1 (what is left shows the layers below)

so each channel comes from the highest layer that sets it at full weight, a half-weighted
layer is half way between its value and the layers' below, and two actions crossfading on one
layer blend into each other (three.js's mixer accumulates the same way, onto the original
value). A channel no layer sets stays at rest.

A `Mixer` is an `AnimationSource`: the engine adds it like a clip. Bound to a joint graph it
gives a `MixerSampler`, whose `values(t)` the engine's batch poses for every character at once
(`PoseBatch.set_values`), computing only the joints the layers' clips and streams can turn.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from snhc.content.arguments import finite_number
from snhc.content.bap import NUM_BAPS
from snhc.content.errors import ConfigError
from snhc.engine.mixer.action import Action
from snhc.engine.mixer.track import LiveTrack, Track, track_of
from snhc.engine.sources.bapfile import BapFileSource
from snhc.engine.sources.base import AnimationSource, SourceGroup, Times

if TYPE_CHECKING:
    from snhc.content.diagnostics import Diagnostic
    from snhc.engine.pose import JointGraph, Pose


class Layer:
    """Actions mixed together onto the layers below; `weight` scales all of them."""

    def __init__(self, mixer: Mixer, name: str = "", weight: float = 1.0) -> None:
        self.mixer = mixer
        self.name = name
        self.weight = finite_number(weight, "weight", least=0.0)
        self.actions: list[Action] = []

    def play(self, source: AnimationSource | Track, *, start: float = 0.0, loop: bool = False,
             weight: float = 1.0) -> Action:
        """An action of `source` (a clip source, a live source or a track) on this layer."""
        track = source if isinstance(source, Track) else track_of(source)
        action = Action(track, start=start, loop=loop, weight=weight)
        self.actions.append(action)
        self.mixer._changed()
        return action


class Mixer(SourceGroup, AnimationSource):  # the source hooks reach every layer's source
    """Layers of actions (bottom first) as one animation source. `period`, when given, is the
    mixer's length, and a looping character wraps its time at it (`sequence(loop=True)`)."""

    def __init__(self, name: str = "", *, period: float | None = None) -> None:
        self.layers: list[Layer] = []
        self.period = None if period is None else finite_number(period, "period", least=0.0)
        self._name = name
        self._changed()

    def layer(self, name: str = "", weight: float = 1.0) -> Layer:
        """A new layer on top of the others."""
        layer = Layer(self, name, weight)
        self.layers.append(layer)
        return layer

    # -- what the engine reads (kept up to date as layers and actions are added) ------------
    def _changed(self) -> None:
        actions = self.actions()
        tracks = [a.track for a in actions]
        live = [t for t in tracks if isinstance(t, LiveTrack)]
        self.name = self._name or " + ".join(dict.fromkeys(t.name for t in reversed(tracks)))
        self.fps = (live or tracks)[0].fps if tracks else 30.0
        ends = [a.end for a in actions]
        self.duration = (None if live or not tracks else self.period if self.period is not None
                         else max(e for e in ends if e is not None))
        self.diagnostics: tuple[Diagnostic, ...] = tuple(
            d for s in self.sources() for d in s.diagnostics)
        channels = np.zeros(NUM_BAPS, dtype=bool)
        self.active = np.zeros(NUM_BAPS, dtype=bool)  # (296,) what can turn a joint
        for t in tracks:
            channels |= t.channels
            self.active |= t.active
        self.columns = np.flatnonzero(channels)  # the channels any track may set or move

    def actions(self) -> list[Action]:
        return [a for layer in self.layers for a in layer.actions]

    def sources(self) -> list[AnimationSource]:
        """Each source the layers play, once, bottom layer first."""
        found: dict[int, AnimationSource] = {}
        for a in self.actions():
            found.setdefault(id(a.track.source), a.track.source)
        return list(found.values())

    # -- mixing --------------------------------------------------------------------------
    def values(self, t: Times | float, loop: bool = False) -> np.ndarray:
        """(n, 296) the mixed BAP values in SI units (radians; metres for 181-183) at mixer
        times t (n,); `loop` wraps t at the mixer's length."""
        times = np.atleast_1d(np.asarray(t, dtype=np.float64))
        if loop and self.duration:
            times = np.mod(times, self.duration)
        cols, n = self.columns, len(times)
        out = np.zeros((n, len(cols)))
        for layer in self.layers:
            acc = np.zeros((n, len(cols)))
            wsum = np.zeros((n, len(cols)))
            for action in layer.actions:
                w = action.weight_at(times) * layer.weight
                sets = action.track.sets[cols]
                if not (w.any() and sets.any()):
                    continue
                ws = w[:, None] * sets
                acc += ws * action.track.values(action.clip_times(times), action.loop, cols)
                wsum += ws
            full = wsum >= 1.0
            out = np.where(full, acc / np.where(full, wsum, 1.0), acc + (1.0 - wsum) * out)
        si = np.zeros((n, NUM_BAPS))
        si[:, cols] = out
        return si

    def bind(self, graph: JointGraph) -> MixerSampler:
        return MixerSampler(self, graph)

    @property
    def status(self) -> str:
        return "  ".join(text for source in self.sources() if (text := source.status))


class MixerSampler:
    """A mixer bound to one joint graph: values for the batch, or poses (reference path)."""

    def __init__(self, mixer: Mixer, graph: JointGraph) -> None:
        self.mixer = mixer
        self.graph = graph

    def values(self, t: Times, loop: bool = False) -> np.ndarray:
        """(n, 296) mixed SI values at clip times t (n,) (`PoseBatch.set_values` poses them)."""
        return self.mixer.values(t, loop)

    def sample(self, t: Times | float, loop: bool = False) -> Pose:
        from snhc.engine.pose import pose_from_values

        return pose_from_values(self.graph, self.values(np.atleast_1d(t), loop))

    @property
    def turning(self) -> np.ndarray:
        """(J,) bool: the joints some layer's clip or stream can turn."""
        return self.graph.turning(self.mixer.active)

    def report(self) -> str:
        used = [int(n) for n in np.flatnonzero(self.mixer.active) + 1]
        return self.graph.report(used=used)

    def mark(self, stage: str) -> None:
        """Each live layer's last frame passed `stage` (engine/latency.py)."""
        for action in self.mixer.actions():
            track = action.track
            if isinstance(track, LiveTrack):
                track.live.mark(track.shown, stage)


def sequence(sources: Sequence[AnimationSource], crossfade: float = 0.0, *, loop: bool = False,
             name: str = "") -> Mixer:
    """The clips one after another on one layer, each crossfading into the next over
    `crossfade` seconds (the fade ends as the clip does). With `loop` the last crossfades
    back into the first, and the mixer's `period` is one cycle: a looping character plays
    it without a seam. `crossfade` may be at most half of the shortest clip."""
    crossfade = finite_number(crossfade, "crossfade", least=0.0)
    if not sources:
        raise ConfigError("a sequence needs at least one clip")
    mixer = Mixer(name or " > ".join(s.name for s in sources))
    layer = mixer.layer("sequence")
    tracks = [track_of(s) for s in sources]
    for t in tracks:
        if t.duration is None:
            raise ConfigError(f"{t.name}: a live stream has no end to crossfade from; play it "
                              "on a layer of its own")
        if 2 * crossfade > t.duration + 1e-9:
            raise ConfigError(f"a crossfade of {crossfade:g} s is more than half of {t.name} "
                              f"({t.duration:g} s)")
    if loop and len(tracks) > 1:
        # One cycle from t = 0: the first clip is already crossfade seconds in (its fade-in
        # is the previous cycle's tail), and a second action of it fades in at the end.
        tracks = [*tracks, tracks[0]]
        start = -crossfade
    else:
        start = 0.0
    previous: Action | None = None
    for track in tracks:
        action = layer.play(track, start=start)
        if previous is not None:
            previous.crossfade_to(action, crossfade)
        previous, start = action, start + (track.duration or 0.0) - crossfade
    if loop:
        mixer.period = (sum(t.duration or 0.0 for t in tracks[:-1]) - (len(tracks) - 1)
                        * crossfade) if len(tracks) > 1 else tracks[0].duration
        mixer._changed()
    return mixer


def layered(base: AnimationSource, top: AnimationSource, *, loop_base: bool = True,
            name: str = "") -> Mixer:
    """`top` (a live head, say) over `base` (a body clip, looping on the spot: `in_place`):
    each channel `top` sets is its, every other one the base's."""
    mixer = Mixer(name or f"{top.name} over {base.name}")
    if loop_base and isinstance(base, BapFileSource):
        base = in_place(base)
    mixer.layer("body").play(base, loop=loop_base)
    mixer.layer("top").play(top)
    return mixer


TRAVEL = slice(181, 183)  # 0-based columns of BAPs 182-183: the root's lateral and frontal moves


def in_place(clip: BapFileSource) -> BapFileSource:
    """`clip` with its root's net horizontal travel taken out (BAPs 182-183 less the straight
    line from the first frame's to the last's): a walk under a live head loops on the spot,
    where the camera frames the body, instead of walking out of view and jumping back at each
    loop; a sway or an idle, which ends where it starts, is unchanged."""
    values = clip.clip.values
    drift = values[-1, TRAVEL] - values[0, TRAVEL]
    if not drift.any():
        return clip
    ramp = np.linspace(0.0, 1.0, len(values))[:, None]
    moved = values.copy()
    moved[:, TRAVEL] -= np.rint(ramp * drift).astype(values.dtype)
    still = BapFileSource(clip.path, clip=dataclasses.replace(clip.clip, values=moved))
    still.name = clip.name
    return still
