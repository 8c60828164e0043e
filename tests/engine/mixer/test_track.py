"""Tracks: a clip's values at and between its frames, the channels it sets; a live stream's."""

from __future__ import annotations

import numpy as np
import pytest
from livehead import HEAD, push_head

from snhc.content.bap import UNIT_SI
from snhc.content.errors import SourceError
from snhc.engine.mixer import ClipTrack, LiveTrack, track_of
from snhc.engine.mixer.mixer import Mixer

ALL = np.arange(296)


def test_a_clip_track_gives_the_files_values_at_its_frames_and_lerps_between(clip):
    source = clip("applause")
    track = track_of(source)
    assert isinstance(track, ClipTrack) and track.duration == pytest.approx(59 / 30)
    values = source.clip.values * UNIT_SI
    k = np.arange(59)
    np.testing.assert_allclose(track.values(k / 30, False, ALL), values, atol=1e-15)
    half = track.values((k[:-1] + 0.5) / 30, False, ALL)
    np.testing.assert_allclose(half, (values[:-1] + values[1:]) / 2, atol=1e-15)
    # held at the ends, or wrapped: the final period blends back to frame 0
    np.testing.assert_allclose(track.values(np.array([-1.0, 9.0]), False, ALL),
                               values[[0, -1]], atol=1e-15)
    np.testing.assert_allclose(track.values(np.array([58.5 / 30]), True, ALL)[0],
                               (values[-1] + values[0]) / 2, atol=1e-15)


def test_a_clip_sets_the_channels_its_masks_name(clip, idle):
    applause = track_of(clip("applause"))
    assert np.array_equal(applause.sets, applause.clip.masks.any(axis=0))
    assert applause.sets.sum() == 44 and not applause.sets[47:50].any()  # no head in applause
    idle_track = track_of(idle)
    assert not idle_track.sets[47:50].any()  # the idle leaves the head to the tracker
    assert idle_track.sets[181]  # and moves the pelvis sideways (BAP 182, mm)


def test_a_live_track_sets_what_was_pushed(head):
    track = track_of(head)
    assert isinstance(track, LiveTrack) and track.duration is None
    assert np.array_equal(track.active, HEAD) and not track.sets.any()
    assert track.values(np.array([0.0]), False, ALL).shape == (1, 296)
    push_head(head, 1000, -2000, 0)
    assert np.array_equal(track.sets, HEAD)
    np.testing.assert_allclose(track.values(np.array([5.0]), False, np.array([47, 48]))[0],
                               [0.01, -0.02])


def test_only_clips_and_live_streams_play_in_a_layer(clip):
    with pytest.raises(SourceError, match="cannot play in a layer"):
        track_of(Mixer("nested"))
