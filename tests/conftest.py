"""Shared fixtures: the real third-party data in ../shared/data, and a headless GL context.

Real data is never copied into the project. Tests that need it use `shared_data`; they skip
with a reason when it is absent, except under CI (CI=true), where it must be there.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")

REPO = Path(__file__).resolve().parent.parent
SHARED_DATA = Path(os.environ.get("SNHC_SHARED_DATA", REPO.parent / "shared" / "data"))


def _need_data(path: Path) -> Path:
    if path.exists():
        return path
    reason = f"real data not found: {path} (set SNHC_SHARED_DATA or place ../shared/data)"
    if os.environ.get("CI") == "true":
        pytest.fail(reason + " -- CI always has it")
    pytest.skip(reason)


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """The root of ../shared/data (skip if absent, fail under CI)."""
    return _need_data(SHARED_DATA)


@pytest.fixture
def data_file(shared_data: Path):
    """`data_file("vrml/nancy_3name3d_v1.2b.wrl")` -> an existing Path under shared/data."""

    def get(rel: str) -> Path:
        return _need_data(shared_data / rel)

    return get


@pytest.fixture(scope="session")
def converted(shared_data: Path):
    """`converted("vrml/nancy_3name3d_v1.2b.wrl")` -> its Conversion, converted once a session."""
    from snhc.content.convert import convert

    cache: dict = {}

    def get(rel: str):
        if rel not in cache:
            cache[rel] = convert(_need_data(shared_data / rel))
        return cache[rel]

    return get


@pytest.fixture(scope="session")
def _gl_session():
    moderngl = pytest.importorskip("moderngl")
    try:
        ctx = moderngl.create_standalone_context(require=330, backend="egl")
    except Exception as exc:  # no EGL on this machine
        if os.environ.get("CI") == "true":
            raise
        pytest.skip(f"no EGL context: {exc}")
    yield ctx
    ctx.release()


def _reset_gl_state(ctx) -> None:
    """GL's defaults for what a test may change, as moderngl's own test fixture resets them."""
    import moderngl

    ctx.enable_only(moderngl.NOTHING)  # no depth test, culling, blending, ...
    ctx.blend_func = moderngl.DEFAULT_BLENDING
    ctx.blend_equation = moderngl.FUNC_ADD
    ctx.depth_func = "<"
    ctx.front_face = "ccw"
    ctx.cull_face = "back"
    ctx.wireframe = False
    ctx.polygon_offset = 0.0, 0.0
    ctx.point_size = 1.0
    ctx.line_width = 1.0
    ctx.scissor = None


@pytest.fixture
def ctx(_gl_session) -> Iterator:
    """A headless EGL moderngl context, shared by the session: each test gets it with GL's
    default state, and no GL error before or after."""
    assert _gl_session.error == "GL_NO_ERROR"
    _reset_gl_state(_gl_session)
    yield _gl_session
    assert _gl_session.error == "GL_NO_ERROR"


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark every test that reads ../shared/data `real_data`: `pytest -m "not real_data"` is
    what a clean clone without the data runs (the rest skip there, and fail under CI=true)."""
    for item in items:
        if {"shared_data", "data_file"} & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.real_data)
