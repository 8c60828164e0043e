"""The source contract: the base class's no-op hooks, the sampler protocol, the plugin check."""

from __future__ import annotations

from importlib.metadata import EntryPoint

import numpy as np
import pytest

from snhc.content.errors import SourceError
from snhc.engine import sources
from snhc.engine.sources.bapfile import BapFileSource
from snhc.engine.sources.base import AnimationSource, Sampler
from snhc.engine.sources.live import LiveSource


class Still(AnimationSource):
    """The least a source must say: name, rate, length and how to bind."""

    name, fps, duration = "still", 10.0, 1.0

    def bind(self, graph):
        from snhc.engine.pose import rest_pose

        class Rest:
            def sample(self, t, loop=False):
                return rest_pose(graph, len(np.atleast_1d(t)))

            def report(self) -> str:
                return "nothing moves"

        return Rest()


def test_a_source_needs_bind_and_gets_no_op_hooks(hanim_graph):
    with pytest.raises(TypeError):
        AnimationSource()  # type: ignore[abstract]
    still = Still()
    still.start(), still.recalibrate(), still.close()  # the base class's hooks do nothing
    sampler = still.bind(hanim_graph)
    assert isinstance(sampler, Sampler)
    assert sampler.sample(np.array([0.0, 0.5])).count == 2


def test_the_file_and_live_sources_keep_the_contract(data_file, hanim_graph):
    for source in (BapFileSource(data_file("bap/epfl_1998/applause.bap")), LiveSource()):
        assert isinstance(source, AnimationSource)
        sampler = source.bind(hanim_graph)
        assert isinstance(sampler, Sampler)
        assert "l_shoulder" in sampler.report()
        assert sampler.sample(np.array([0.0, 0.1])).count in (1, 2)  # live: one present pose


def test_a_plugin_that_is_not_a_source_is_refused(monkeypatch):
    fake = EntryPoint("fake", "snhc.engine.sources.live:LiveFrame", sources.GROUP)
    monkeypatch.setattr(sources, "available_sources", lambda: {"fake": fake})
    with pytest.raises(SourceError, match="'fake'.*not an AnimationSource"):
        sources.source_class("fake")
