"""Layered animation: clips and live streams mixed per BAP channel, with weights and fades.

Anchored on three.js `src/animation/` (AnimationMixer, AnimationAction, crossFadeTo), one small
class per concept:

- `track.py`: a `Track` is what an action plays, BAP values over time and the channels it sets
  (`ClipTrack`: a .bap or .bvh clip; `LiveTrack`: a live stream such as the head tracker);
- `action.py`: an `Action` is a track played from a start time, looping or not, with a weight
  and fades in and out (`crossfade_to`);
- `mixer.py`: a `Mixer` is an animation source made of `Layer`s, bottom first; each BAP
  channel comes from the highest layer that sets it, blended by weight onto what lies below.
  `sequence` plays clips one after another with crossfades, `layered` puts a live stream on a
  body clip.

    mixer = layered(open_source("content/default/idle.bap"), TrackerSource("0"))
    engine.add_character(body, mixer)         # the body breathes under the live head

Mixing is in BAP values (radians, metres), before the pose: the engine's batch poses the mixed
values of every character at once (`PoseBatch.set_values`). See docs/engine.md, "Layers".
"""

from snhc.engine.mixer.action import Action
from snhc.engine.mixer.mixer import Layer, Mixer, MixerSampler, layered, sequence
from snhc.engine.mixer.track import ClipTrack, LiveTrack, Track, track_of

__all__ = ["Action", "ClipTrack", "Layer", "LiveTrack", "Mixer", "MixerSampler", "Track",
           "layered", "sequence", "track_of"]
