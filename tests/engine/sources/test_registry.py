"""Sources are found through the `snhc.sources` entry-point group."""

from __future__ import annotations

import sys

import pytest

from content.errors import SnhcError
from engine.sources import available_sources, open_source, source_class
from engine.sources.bapfile import BapFileSource


def test_bap_and_tracker_are_registered_without_importing_them():
    found = available_sources()
    assert found["bap"].value == "engine.sources.bapfile:BapFileSource"
    assert found["tracker"].value == "tracker.live:TrackerSource"
    assert "torch" not in sys.modules


def test_bap_plugin_loads_the_file_source():
    assert source_class("bap") is BapFileSource


def test_unknown_plugin_is_a_user_error():
    with pytest.raises(SnhcError, match="no animation source named 'nope'"):
        source_class("nope")


def test_missing_file_is_a_user_error(tmp_path):
    with pytest.raises(SnhcError, match="no such animation file"):
        open_source(tmp_path / "missing.bap")
