"""Shared inputs of the render tests: a real .bap clip and a real VRML body (skip when absent)."""

from __future__ import annotations

import pytest


@pytest.fixture
def applause(data_file) -> str:
    return str(data_file("bap/epfl_1998/applause.bap"))


@pytest.fixture
def nancy(data_file) -> str:
    return str(data_file("vrml/nancy_3name3d_v1.2b.wrl"))
