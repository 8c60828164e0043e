"""The file backend: a render through the engine loop (frames read back asynchronously) is
pixel for pixel what the synchronous path draws, and its outputs appear only when complete."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from snhc.content.load import load_body
from snhc.engine.engine import Engine
from snhc.engine.loop.headless import render_frames
from snhc.engine.render.renderer import Renderer
from snhc.engine.sources.bapfile import BapFileSource

SIZE = (160, 120)


@pytest.fixture
def scene(ctx, data_file):
    """`scene(samples)`: Nancy clapping, framed for a SIZE image (multisampled if asked, as
    the README's pictures are)."""
    body = load_body(data_file("vrml/nancy_3name3d_v1.2b.wrl"))
    applause = data_file("bap/epfl_1998/applause.bap")

    def make(samples: int = 0) -> Engine:
        engine = Engine(Renderer(ctx, SIZE, samples=samples))
        engine.add_lineup(body, [(BapFileSource(applause), 0.0)])
        engine.frame_camera("three-quarter", aspect=SIZE[0] / SIZE[1])
        return engine

    return make


@pytest.mark.parametrize(("samples", "depth"), [(0, 3), (0, 2), (4, 3)])
def test_a_render_is_pixel_identical_to_the_synchronous_frames(scene, tmp_path, samples, depth):
    frames = range(10, 24)
    engine = scene(samples)
    render_frames(engine, frames, tmp_path / "out", "png", sheet=tmp_path / "sheet.png",
                  quiet=True, depth=depth)
    reference = scene(samples)  # today's path: each frame drawn and read back before the next
    for k in frames:
        png = np.asarray(Image.open(tmp_path / "out" / f"frame_{k:05d}.png").convert("RGB"))
        assert np.array_equal(png, reference.render_frame(k)), f"frame {k}"
    assert len({(tmp_path / "out" / f"frame_{k:05d}.png").read_bytes() for k in frames}) > 7
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "sheet.png"]
    for done in (engine, reference):
        done.renderer.release()


def test_a_failure_midway_leaves_no_partial_output(scene, tmp_path):
    engine = scene()
    real = engine.update
    calls = []

    def failing(t):
        calls.append(t)
        if len(calls) == 5:  # two frames written, three in the ring
            raise RuntimeError("the GPU went away")
        real(t)

    engine.update = failing
    (tmp_path / "clip.gif").write_bytes(b"the earlier render")
    with pytest.raises(RuntimeError, match="went away"):
        render_frames(engine, range(20), tmp_path / "clip.gif", "gif", quiet=True)
    assert (tmp_path / "clip.gif").read_bytes() == b"the earlier render"
    assert [p.name for p in tmp_path.iterdir()] == ["clip.gif"]
    engine.renderer.release()


def test_a_full_disk_in_the_encoder_thread_is_one_error_and_leaves_nothing(scene, tmp_path,
                                                                           monkeypatch):
    from snhc.content.errors import OutputError
    from snhc.engine.video import GifWriter

    real = GifWriter._write
    written = []

    def full(self, rgb, number):  # the disk fills up at the fifth frame, on the encoder thread
        if len(written) == 4:
            raise OSError(28, "No space left on device")
        written.append(number)
        real(self, rgb, number)

    monkeypatch.setattr(GifWriter, "_write", full)
    engine = scene()
    (tmp_path / "clip.gif").write_bytes(b"the earlier render")
    with pytest.raises(OutputError, match="clip.gif: cannot write: No space left on device"):
        render_frames(engine, range(30), tmp_path / "clip.gif", "gif", quiet=True)
    assert written == [0, 1, 2, 3]
    assert (tmp_path / "clip.gif").read_bytes() == b"the earlier render"
    assert [p.name for p in tmp_path.iterdir()] == ["clip.gif"]
    engine.renderer.release()
