"""Real clips for the mixer's tests: the EPFL files, the project's own idle and demo."""

from __future__ import annotations

from pathlib import Path

import pytest
from livehead import HEAD

from snhc.engine.sources.bapfile import BapFileSource
from snhc.engine.sources.live import LiveSource

DEFAULT = Path(__file__).resolve().parents[3] / "content" / "default"


@pytest.fixture
def clip(data_file):
    """`clip("applause")` -> a BapFileSource of bap/epfl_1998/applause.bap."""
    return lambda name: BapFileSource(data_file(f"bap/epfl_1998/{name}.bap"))


@pytest.fixture
def idle() -> BapFileSource:
    return BapFileSource(DEFAULT / "idle.bap")


@pytest.fixture
def head() -> LiveSource:
    """A live head: BAPs 48-50 only, nothing pushed yet."""
    return LiveSource(fps=30.0, name="head", channels=HEAD)

