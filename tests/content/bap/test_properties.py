"""Properties over random clips: write -> read is the identity; bulk and streaming agree on
any spacing, comments and blank lines."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snhc.content.bap import BapClip, iter_bap_frames, read_bap, write_bap


@st.composite
def clips(draw) -> BapClip:
    nbaps = draw(st.sampled_from([186, 296]))
    frames = draw(st.integers(0, 12))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    masks = np.zeros((frames, 296), dtype=bool)
    masks[:, :nbaps] = rng.random((frames, nbaps)) < draw(st.sampled_from([0.0, 0.02, 0.3, 1.0]))
    raw = rng.integers(-400_000, 400_000, size=(frames, 296)) * masks
    held = np.zeros_like(raw)
    state = np.zeros(296, dtype=np.int64)
    for f in range(frames):
        state[masks[f]] = raw[f, masks[f]]
        held[f] = state
    numbers = np.cumsum(rng.integers(1, 3, size=frames)) - 1
    fps = draw(st.sampled_from([5.0, 25.0, 29.97, 12.5]))
    return BapClip("3.1" if nbaps == 186 else "3.2", "prop", fps, held, masks, numbers, nbaps)


@settings(max_examples=40, deadline=None)
@given(clips())
def test_write_then_read_is_the_identity(tmp_path_factory, clip):
    path = write_bap(clip, tmp_path_factory.mktemp("p") / "c.bap")
    back = read_bap(path)
    assert (back.nbaps, back.fps, back.name) == (clip.nbaps, clip.fps, clip.name)
    assert np.array_equal(back.values, clip.values)
    assert np.array_equal(back.masks, clip.masks)
    assert np.array_equal(back.frame_numbers, clip.frame_numbers)


@pytest.mark.slow
@settings(max_examples=40, deadline=None)
@given(clips(), st.integers(0, 2**32 - 1))
def test_any_spacing_and_comments_read_the_same(tmp_path_factory, clip, seed):
    rng = np.random.default_rng(seed)
    text = write_bap(clip, tmp_path_factory.mktemp("p") / "c.bap").read_text()
    messy = []
    for line in text.splitlines():
        if rng.random() < 0.2:
            messy.append(rng.choice(["", "   ", "# a comment", "\t# indented comment"]))
        gaps = [rng.choice([" ", "  ", "\t", " \t "]) for _ in range(line.count(" "))]
        parts = line.split(" ")
        line = "".join(p + g for p, g in zip(parts, [*gaps, ""], strict=True))
        messy.append(rng.choice(["", " ", "\t"]) + line + rng.choice(["", " ", "\t "]))
    path = tmp_path_factory.mktemp("m") / "messy.bap"
    path.write_text("\n".join(messy) + "\n")
    back = read_bap(path)
    assert np.array_equal(back.values, clip.values)
    assert np.array_equal(back.masks, clip.masks)
    frames = list(iter_bap_frames(messy))
    assert np.array_equal(np.array([f.values for f in frames]).reshape(-1, 296), clip.values)
