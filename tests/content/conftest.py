"""Fixtures for the content tests: real models converted once per test session."""

from __future__ import annotations

import os

import pytest

from snhc.content.convert import convert


@pytest.fixture(scope="session")
def converted(shared_data):
    """`converted("vrml/nancy_3name3d_v1.2b.wrl")` → its Conversion, converted once."""
    cache = {}

    def get(rel: str):
        if rel not in cache:
            path = shared_data / rel
            if not path.exists():
                if os.environ.get("CI") == "true":
                    pytest.fail(f"missing {path} -- CI always has the real data")
                pytest.skip(f"missing {path}")
            cache[rel] = convert(path)
        return cache[rel]

    return get
