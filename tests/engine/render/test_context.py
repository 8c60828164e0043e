"""Headless contexts: EGL first, OSMesa as the fallback, a clear error when neither works."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from snhc.content.errors import SnhcError
from snhc.engine.render import context

HERE = Path(__file__).resolve().parent

# Run in a child: a second EGL context made and released here would unbind the session's.
CHILD = """
import numpy as np
from boxbodies import box_humanoid, rest_palettes
from snhc.engine.render import Camera, Renderer, headless_context, release_context

body = box_humanoid()
for attempt in range(2):  # a context released with eglReleaseThread, then a fresh one
    ctx = headless_context((64, 48))
    assert ctx.version_code >= 330, ctx.version_code
    r = Renderer(ctx, (64, 48))
    r.render([(r.add_body(body), rest_palettes(body))], Camera.preset("front", body.bounds()))
    img = r.read_rgb()
    assert img.shape == (48, 64, 3) and (img[..., 0] > img[..., 1] + 60).sum() > 50
    assert ctx.error == "GL_NO_ERROR"
    r.release()
    release_context(ctx)
print("ok")
"""


@pytest.mark.slow
def test_egl_context_renders_releases_and_can_be_made_again():
    proc = subprocess.run([sys.executable, "-c", CHILD], cwd=HERE, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == "ok", proc.stderr


def test_falls_back_to_osmesa_when_egl_fails(monkeypatch):
    calls = []

    def no_egl(**kwargs):
        calls.append(kwargs)
        raise RuntimeError("no EGL device")

    monkeypatch.setattr(context.moderngl, "create_standalone_context", no_egl)
    monkeypatch.setattr(context, "_osmesa_context", lambda size: ("osmesa", size))
    assert context.headless_context((32, 16)) == ("osmesa", (32, 16))
    assert calls == [{"require": 330, "backend": "egl"}]


def test_says_what_to_install_when_no_context_can_be_made(monkeypatch):
    def fail(*args, **kwargs):
        raise RuntimeError("nothing here")

    monkeypatch.setattr(context.moderngl, "create_standalone_context", fail)
    monkeypatch.setattr(context, "_osmesa_context", fail)
    with pytest.raises(SnhcError, match="EGL failed .*OSMesa failed .*libegl1"):
        context.headless_context()


OSMESA_CHILD = """
from boxbodies import box_humanoid, rest_palettes
from snhc.engine.render import Camera, Renderer
from snhc.engine.render.context import _osmesa_context

body = box_humanoid()
ctx = _osmesa_context((64, 48))
r = Renderer(ctx, (64, 48))
r.render([(r.add_body(body), rest_palettes(body))], Camera.preset("front", body.bounds()))
img = r.read_rgb()
assert img.shape == (48, 64, 3) and (img[..., 0] > img[..., 1] + 60).sum() > 50
assert ctx.error == "GL_NO_ERROR"
print(ctx.info["GL_RENDERER"])
"""


def test_the_osmesa_fallback_really_renders():
    import ctypes.util

    if not ctypes.util.find_library("OSMesa"):  # optional: newer Mesa releases dropped it
        pytest.skip("libOSMesa not installed (tools/setup.sh installs libosmesa6 if offered)")
    proc = subprocess.run([sys.executable, "-c", OSMESA_CHILD], cwd=HERE, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip(), proc.stderr
