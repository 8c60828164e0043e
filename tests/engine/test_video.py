"""engine.video: the frame writers (exact GIF timing, streaming, temporary + rename), the
output checks, and the progress line."""

from __future__ import annotations

import io
import os

import numpy as np
import pytest
from PIL import Image

from snhc.content.errors import OutputError
from snhc.engine.video import Progress, open_writer


def frames(n: int, size=(48, 32)) -> list[np.ndarray]:
    """n distinct frames: a bar that moves one column a frame over a gradient."""
    w, h = size
    base = np.zeros((h, w, 3), np.uint8)
    base[..., 0] = np.linspace(0, 255, w, dtype=np.uint8)
    out = []
    for i in range(n):
        rgb = base.copy()
        rgb[:, i % w] = (255, 255, 0)
        out.append(rgb)
    return out


def gif_delays(path) -> list[int]:
    with Image.open(path) as im:
        delays = []
        for i in range(im.n_frames):
            im.seek(i)
            delays.append(im.info["duration"])
        return delays


@pytest.mark.parametrize("fps", [30.0, 25.0, 10.0, 7.0])
def test_gif_lasts_the_clip_to_the_centisecond_and_keeps_every_frame(tmp_path, fps):
    n = 59
    path = tmp_path / "clip.gif"
    with open_writer(path, fps, (48, 32)) as writer:
        for rgb in frames(n):
            writer.write(rgb)
    delays = gif_delays(path)
    assert len(delays) == n
    assert sum(delays) == pytest.approx(1000 * n / fps, abs=10)  # to 1/100 s, never 1 frame
    assert all(abs(d - 1000 / fps) <= 10 for d in delays)  # each as close as 1/100 s allows
    with Image.open(path) as im:
        assert im.info.get("loop") == 0  # loops forever
        im.seek(17)
        assert np.asarray(im.convert("RGB"))[5, 17].tolist() == [255, 255, 0]


def test_identical_frames_are_not_merged(tmp_path):
    path = tmp_path / "still.gif"
    same = frames(1)[0]
    with open_writer(path, 30, (48, 32)) as writer:
        for _ in range(30):
            writer.write(same)
    delays = gif_delays(path)
    assert len(delays) == 30 and sum(delays) == 1000  # a still second stays 30 frames, 1 s


STREAM_CHECK = """
import sys
from pathlib import Path
import numpy as np
from snhc.engine.video import GifWriter
w, h, n = 160, 120, 1000
base = np.zeros((h, w, 3), np.uint8)
base[..., 0] = np.linspace(0, 255, w, dtype=np.uint8)
frames = [base.copy() for _ in range(8)]
for i, f in enumerate(frames):
    f[:, i * 10] = 255
writer = GifWriter(Path(sys.argv[1]), 30, (w, h))
writer.write(frames[0])
before = int(open('/proc/self/status').read().split('VmHWM:')[1].split()[0])
for i in range(1, n):
    writer.write(frames[i % 8])
writer.close()
print((int(open('/proc/self/status').read().split('VmHWM:')[1].split()[0]) - before) / 1024)
"""


@pytest.mark.slow
def test_gif_frames_are_streamed_not_held(tmp_path):
    """Peak resident memory while writing 1,000 frames of 160x120 (pillow's own allocations
    are invisible to tracemalloc, so a fresh process measures it): pillow's multi-frame save,
    holding them, grew it by about 40 MB; streamed, it stays within a few MB."""
    import subprocess
    import sys

    path = tmp_path / "long.gif"
    done = subprocess.run([sys.executable, "-c", STREAM_CHECK, str(path)], capture_output=True,
                          text=True, timeout=120, env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stderr
    growth_mb = float(done.stdout)
    assert growth_mb < 10, f"resident memory grew {growth_mb:.1f} MB"
    assert len(gif_delays(path)) == 1000


def test_mp4_and_png_frames(tmp_path):
    import imageio.v2 as imageio

    mp4 = open_writer(tmp_path / "clip.mp4", 30, (48, 32))
    folder = open_writer(f"{tmp_path / 'frames'}/", 30, (48, 32), first=639)
    for rgb in frames(5):
        mp4.write(rgb)
        folder.write(rgb)
    assert mp4.close() == tmp_path / "clip.mp4"
    folder.close()
    reader = imageio.get_reader(str(tmp_path / "clip.mp4"))
    assert reader.get_meta_data()["fps"] == 30 and len(list(reader.iter_data())) == 5
    assert sorted(p.name for p in (tmp_path / "frames").iterdir()) == [
        f"frame_{k:05d}.png" for k in range(639, 644)]


@pytest.mark.parametrize("name", ["keep.gif", "keep.mp4", "keep/"])
def test_an_aborted_output_leaves_what_was_there(tmp_path, name):
    target = tmp_path / name
    if name.endswith("/"):
        target.mkdir()
        (target / "frame_00000.png").write_bytes(b"old")
    else:
        target.write_bytes(b"old")
    before = sorted(p.name for p in tmp_path.rglob("*"))
    with pytest.raises(KeyboardInterrupt):
        with open_writer(target, 30, (48, 32)) as writer:
            for k, rgb in enumerate(frames(4)):
                writer.write(rgb)
                if k == 2:
                    raise KeyboardInterrupt
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # no temporary left
    kept = target / "frame_00000.png" if name.endswith("/") else target
    assert kept.read_bytes() == b"old"


def test_the_temporary_is_hidden_beside_the_output_until_close(tmp_path):
    writer = open_writer(tmp_path / "clip.gif", 30, (48, 32))
    writer.write(frames(1)[0])
    (hidden,) = tmp_path.iterdir()
    assert hidden.name.startswith(".clip.") and not (tmp_path / "clip.gif").exists()
    writer.close()
    assert [p.name for p in tmp_path.iterdir()] == ["clip.gif"]


@pytest.mark.parametrize(
    ("out", "message"),
    [
        ("{tmp}/folder.gif", "is a folder"),
        ("{tmp}/file.txt/x.mp4", "is a file, not a folder"),
        ("{tmp}/file.txt/frames/", "is a file, not a folder"),
        ("{tmp}/file.txt", "give a .mp4, a .gif or a folder"),
        ("/dev/full", "give a .mp4, a .gif or a folder"),
        ("/dev/null/x.mp4", "/dev/null is a file, not a folder"),
        ("/proc/x.gif", "cannot write"),
    ],
)
def test_unwritable_outputs_are_one_clear_error(tmp_path, out, message):
    (tmp_path / "folder.gif").mkdir()
    (tmp_path / "file.txt").write_text("keep")
    with pytest.raises(OutputError, match=message.replace(".", r"\.")):
        open_writer(out.format(tmp=tmp_path), 30, (48, 32))
    assert (tmp_path / "file.txt").read_text() == "keep"


def test_a_device_is_not_an_output(tmp_path):
    (tmp_path / "dev.mp4").symlink_to("/dev/full")
    with pytest.raises(OutputError, match="not a regular file"):
        open_writer(tmp_path / "dev.mp4", 30, (48, 32))


@pytest.mark.parametrize(
    ("name", "fps", "message"),
    [
        ("slow.gif", 0.001, "a GIF frame lasts at most 655.35 s"),
        ("tiny.mp4", 1e-300, "an .mp4 stores 0.001 to 480 fps"),
        ("huge.mp4", 1e300, "an .mp4 stores 0.001 to 480 fps"),
        ("fast.gif", 60, "a GIF plays at most 50 fps"),
        ("nan.gif", float("nan"), "not a positive number"),
        ("odd.mp4", 30, "even width and height"),
    ],
)
def test_frame_rates_and_sizes_a_format_cannot_store(tmp_path, name, fps, message):
    size = (47, 32) if name == "odd.mp4" else (48, 32)
    with pytest.raises(OutputError, match=message):
        open_writer(tmp_path / name, fps, size)
    assert list(tmp_path.iterdir()) == []


def test_progress_off_a_terminal_is_one_final_line():
    stream = io.StringIO()
    bar = Progress(40, label="clip.gif", stream=stream)
    for _ in range(40):
        bar.update()
    bar.close()
    lines = stream.getvalue().splitlines()
    assert len(lines) == 1 and lines[0].startswith("clip.gif: 40/40 frames in ")
    assert lines[0].endswith("frames/s)")
    quiet = io.StringIO()
    Progress(3, quiet=True, stream=quiet).close()
    assert quiet.getvalue() == ""


def test_progress_on_a_terminal_shows_rate_and_eta():
    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    stream = Terminal()
    bar = Progress(10, label="clip.mp4", stream=stream)
    for _ in range(4):
        bar.update()
    bar._bar.refresh()
    shown = stream.getvalue()
    assert "clip.mp4" in shown and "4/10" in shown and "<" in shown  # tqdm: elapsed<eta
    assert "frame/s" in shown or "s/frame" in shown
    bar.close()


@pytest.fixture
def full_disk(tmp_path):
    """A 64 KiB tmpfs (needs the right to mount: root in a container; skipped elsewhere)."""
    import subprocess

    small = tmp_path / "small"
    small.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(small)],
                             capture_output=True)
    if mounted.returncode != 0:
        pytest.skip("cannot mount a small tmpfs here (not root)")
    yield small
    subprocess.run(["umount", str(small)], check=True)


@pytest.mark.parametrize("name", ["clip.mp4", "clip.gif", "frames/"])
def test_a_full_disk_is_one_error_and_leaves_nothing(full_disk, name):
    noise = np.random.default_rng(0).integers(0, 256, (240, 320, 3), dtype=np.uint8)
    writer = open_writer(f"{full_disk}/{name}", 30, (320, 240))
    with pytest.raises(OutputError, match="No space left on device"):
        for _ in range(30):  # 30 frames of noise do not fit in 64 KiB in any format
            writer.write(noise)
        writer.close()
    assert list(full_disk.iterdir()) == []
