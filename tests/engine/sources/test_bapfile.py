"""The `.bap` file source: the file's rate and length, bound to a body's graph."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.engine.sources import open_source
from snhc.engine.sources.bapfile import BapFileSource


def test_applause_rate_length_and_name(data_file):
    src = BapFileSource(data_file("bap/epfl_1998/applause.bap"))
    assert src.name == "applause.bap"
    assert src.fps == 30.0 and src.frames == 59
    assert src.duration == pytest.approx(59 / 30)


def test_open_source_finds_the_bap_plugin_for_paths_and_bap_specs(data_file):
    path = data_file("bap/epfl_1998/welcome.bap")
    for spec in (path, str(path), f"bap:{path}"):
        src = open_source(spec)
        assert isinstance(src, BapFileSource)
        assert src.fps == 10.0 and src.frames == 52  # header: 3.1 welcome.bap 10 52


def test_bind_samples_the_file_on_the_graph(data_file, hanim_graph):
    src = BapFileSource(data_file("bap/epfl_1998/applause.bap"))
    sampler = src.bind(hanim_graph)
    pose = sampler.sample(np.array([0.0, 0.5, 1.0]))
    assert pose.count == 3
    assert pose.rotations.shape == (3, len(hanim_graph.names), 4)
    w = pose.rotations[0, hanim_graph.index("l_shoulder"), 0]  # 5° about one axis
    assert w == pytest.approx(np.cos(np.radians(5.0) / 2), abs=1e-6)


def test_a_clip_in_memory(data_file):
    from snhc.content.bap import read_bap

    clip = read_bap(data_file("bap/epfl_1998/bof.bap"))
    src = BapFileSource(clip=clip)
    assert src.frames == len(clip.values) and src.path is None
    with pytest.raises(TypeError):
        BapFileSource()
