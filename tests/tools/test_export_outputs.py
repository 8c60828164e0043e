"""`snhc export` loses nothing (issue 20, "Data lost"): a fault in the middle of writing (a real
EFBIG from the kernel, a full disk, Ctrl-C) leaves an existing target as it was and no
truncated file; `-o` is never written through a link or over the input under another name; a
`.gltf` never takes someone else's `.bin`, and a failed one leaves no `.bin` behind."""

from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys

import pytest

from snhc.tools.cli import main

EARLIER = b"the earlier export"


@pytest.fixture
def applause(data_file):
    return str(data_file("bap/epfl_1998/applause.bap"))


@pytest.fixture
def walk(data_file):
    return str(data_file("bvh/cmu_walk.bvh"))


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    return err


def names(folder) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def _small_files() -> None:  # in the child: writing past 16 KiB fails with EFBIG
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    resource.setrlimit(resource.RLIMIT_FSIZE, (16 << 10, 16 << 10))


@pytest.mark.slow
@pytest.mark.parametrize("out", ["keep.bvh", "keep.glb", "keep.gltf", "keep.bap"])
def test_a_real_write_fault_midway_leaves_the_earlier_file(tmp_path, applause, walk, out):
    """The kernel refuses the 16 KiB-and-first byte (RLIMIT_FSIZE): every export is larger, so
    the fault comes in the middle of writing it."""
    target = tmp_path / out
    target.write_bytes(EARLIER)
    motion = walk if out.endswith(".bap") else applause
    done = subprocess.run([sys.executable, "-m", "snhc.tools.cli", "export", motion, "-o",
                           str(target)], capture_output=True, text=True, timeout=120,
                          preexec_fn=_small_files, env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert done.returncode == 1, done.stdout + done.stderr
    assert "cannot write: File too large" in done.stderr and "Traceback" not in done.stderr
    assert target.read_bytes() == EARLIER
    assert names(tmp_path) == [out]  # no temporary, no .bin


def test_the_same_exports_fit_without_the_limit(tmp_path, applause):
    """The control: the .bvh of the faulted test is over the limit and is written whole."""
    out = tmp_path / "keep.bvh"
    out.write_bytes(EARLIER)
    assert main(["export", applause, "-o", str(out)]) == 0
    assert out.stat().st_size > 16 << 10 and out.read_text().startswith("HIERARCHY")
    assert names(tmp_path) == ["keep.bvh"]


@pytest.mark.parametrize("out", ["keep.bvh", "keep.glb", "keep.gltf"])
def test_ctrl_c_while_writing_leaves_the_earlier_file(tmp_path, applause, capsys, monkeypatch,
                                                      out):
    import snhc.engine.bvh.writer
    import snhc.engine.gltf.buffer

    target = tmp_path / out
    target.write_bytes(EARLIER)

    def interrupted(*args, **kw):
        raise KeyboardInterrupt  # after the BVH hierarchy, or before the glTF bytes land

    monkeypatch.setattr(snhc.engine.bvh.writer, "_write_rows", interrupted)
    monkeypatch.setattr(snhc.engine.gltf.buffer, "_glb", interrupted)
    monkeypatch.setattr(snhc.engine.gltf.buffer.json, "dumps", interrupted)
    assert main(["export", applause, "-o", str(target)]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert target.read_bytes() == EARLIER and names(tmp_path) == [out]


def test_a_full_disk_while_writing_the_gltf_leaves_no_bin(tmp_path, applause, capsys,
                                                          monkeypatch):
    from pathlib import Path

    real = Path.write_text

    def full(self, *args, **kw):  # the .bin is written; the disk fills up on the JSON
        if self.suffix == ".gltf":
            raise OSError(28, "No space left on device")
        return real(self, *args, **kw)

    monkeypatch.setattr(Path, "write_text", full)
    assert main(["export", applause, "-o", str(tmp_path / "full.gltf")]) == 1
    assert "full.gltf: cannot write: No space left on device" in one_error_line(capsys)
    assert names(tmp_path) == []


def test_an_output_through_a_link_to_a_foreign_file_is_refused(tmp_path, applause, capsys):
    foreign = tmp_path / "someone-elses.bvh"
    foreign.write_bytes(EARLIER)
    (tmp_path / "link.bvh").symlink_to(foreign)
    assert main(["export", applause, "-o", str(tmp_path / "link.bvh")]) == 1
    assert "link.bvh: is a symbolic link to" in one_error_line(capsys)
    assert foreign.read_bytes() == EARLIER and (tmp_path / "link.bvh").is_symlink()


@pytest.mark.parametrize("motion_name, out, link", [
    ("walk.bvh", "walk.bap", "symlink"), ("walk.bvh", "walk.bap", "hardlink"),
    ("clap.bap", "clap.bvh", "symlink"), ("clap.bap", "clap.bvh", "hardlink"),
    ("clap.bap", "clap.glb", "symlink"), ("clap.bap", "clap.glb", "hardlink"),
])
def test_the_input_under_another_name_is_refused(tmp_path, applause, walk, capsys, motion_name,
                                                 out, link):
    motion = tmp_path / motion_name
    motion.write_bytes(open(walk if motion_name.endswith(".bvh") else applause, "rb").read())
    before = motion.read_bytes()
    getattr(tmp_path / out, f"{link}_to")(motion)
    assert main(["export", str(motion), "-o", str(tmp_path / out)]) == 1
    assert "is the input" in one_error_line(capsys)
    assert motion.read_bytes() == before and names(tmp_path) == sorted([motion_name, out])


def test_a_gltf_never_takes_someone_elses_bin(tmp_path, applause, capsys):
    scene_bin = tmp_path / "scene.bin"
    scene_bin.write_bytes(b"another program's buffer")
    assert main(["export", applause, "-o", str(tmp_path / "scene.gltf")]) == 1
    assert "scene.bin: exists and is not the buffer of scene.gltf" in one_error_line(capsys)
    assert scene_bin.read_bytes() == b"another program's buffer"
    assert names(tmp_path) == ["scene.bin"]


def test_a_gltf_export_replaces_its_own_earlier_pair(tmp_path, applause, capsys):
    out = tmp_path / "scene.gltf"
    assert main(["export", applause, "-o", str(out)]) == 0
    first = json.loads(out.read_text())
    assert main(["export", applause, "-o", str(out)]) == 0  # its own .bin: replaced
    assert json.loads(out.read_text()) == first and names(tmp_path) == ["scene.bin",
                                                                        "scene.gltf"]


def test_a_read_only_shelf_of_real_clips_is_never_written(tmp_path, data_file, capsys):
    # ../shared/data is read-only by its modes (files 0444, folders 0555) and every session
    # runs as root, which access(2) lets write anything: `snhc.write_bap(clip, that_file)` and
    # `snhc export walk.bvh -o that_file` rewrote a shared .bap in place
    import shutil

    import snhc

    shelf = tmp_path / "epfl_1998"
    shelf.mkdir()
    sad = shelf / "sad.bap"
    shutil.copyfile(data_file("bap/epfl_1998/sad.bap"), sad)
    before = sad.read_bytes()
    sad.chmod(0o444)
    shelf.chmod(0o555)
    try:
        with pytest.raises(snhc.OutputError, match="is read-only"):
            snhc.write_bap(snhc.read_bap(sad), sad)
        assert main(["export", str(data_file("bvh/cmu_walk.bvh")), "-o", str(sad)]) == 1
        assert "sad.bap: is read-only" in capsys.readouterr().err
        assert main(["export", str(sad), "-o", str(shelf / "sad.bvh")]) == 1
        assert "(read-only)" in capsys.readouterr().err
    finally:
        shelf.chmod(0o755)
    assert sad.read_bytes() == before and sorted(shelf.iterdir()) == [sad]
