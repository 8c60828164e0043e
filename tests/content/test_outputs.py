"""The one set of output checks and the one staging scheme (`snhc.content.outputs`)."""

from __future__ import annotations

import os
import stat

import pytest

from snhc.content.errors import OutputError
from snhc.content.outputs import (
    Staged,
    StagedWriter,
    check_distinct,
    check_file,
    check_folder,
    check_suffix,
    staged_files,
)


@pytest.fixture
def place(tmp_path):
    (tmp_path / "keep.txt").write_text("keep")
    (tmp_path / "input.bap").write_text("the input")
    (tmp_path / "folder").mkdir()
    (tmp_path / "link.bvh").symlink_to(tmp_path / "keep.txt")
    (tmp_path / "dangling.bvh").symlink_to(tmp_path / "nowhere")
    (tmp_path / "hard.bvh").hardlink_to(tmp_path / "input.bap")
    (tmp_path / "ro.bvh").write_text("read-only")
    (tmp_path / "ro.bvh").chmod(0o444)
    return tmp_path


@pytest.mark.parametrize(("name", "message"), [
    ("folder", "is a folder; give a file name"),
    ("keep.txt/x.bvh", "keep.txt is a file, not a folder"),
    ("link.bvh", "is a symbolic link to"),
    ("dangling.bvh", "is not a regular file"),
    ("hard.bvh", "is the input .*input.bap under another name"),
    ("input.bap", "is the input; writing it would destroy it"),
    ("x.glb", "x.glb: a BVH file ends with .bvh"),
])
def test_a_file_output_is_refused_in_one_line(place, name, message):
    with pytest.raises(OutputError, match=message) as refused:
        check_file(place / name, inputs=[place / "input.bap"], suffixes=(".bvh",),
                   what="a BVH file")
    assert "\n" not in str(refused.value)


def test_a_read_only_file_is_refused(place):
    # by its mode bits too: root passes access(2), and the project's sessions run as root
    with pytest.raises(OutputError, match="is read-only"):
        check_file(place / "ro.bvh")


def test_a_read_only_folder_is_refused_even_for_root(tmp_path):
    shelf = tmp_path / "shelf"
    shelf.mkdir()
    shelf.chmod(0o555)
    try:
        with pytest.raises(OutputError, match="cannot write in .*shelf \\(read-only\\)"):
            check_file(shelf / "new.bvh")
        with pytest.raises(OutputError, match="cannot write in .*shelf \\(read-only\\)"):
            check_folder(shelf / "frames")
    finally:
        shelf.chmod(0o755)


def test_devices_folders_and_twice_the_same_file(place):
    with pytest.raises(OutputError, match="is not a regular file"):
        check_file("/dev/full")
    with pytest.raises(OutputError, match="exists and is not a folder"):
        check_folder(place / "keep.txt")
    with pytest.raises(OutputError, match="given twice"):
        check_distinct([place / "a.bap", place / "folder" / ".." / "a.bap"])
    assert check_folder(place / "new" / "frames") == place / "new" / "frames"
    assert check_suffix("X.GLB", (".glb", ".gltf"), "a glTF file") == ".glb"
    with pytest.raises(OutputError, match="ends with .glb or .gltf"):
        check_suffix("x.obj", (".glb", ".gltf"), "a glTF file")


def test_a_staged_file_is_hidden_beside_the_target_until_committed(tmp_path):
    target = tmp_path / "out" / "walk.bvh"
    staged = Staged(target)
    assert staged.tmp.parent == target.parent and staged.tmp.name.startswith(".walk.")
    assert staged.tmp.name.endswith(".partial.bvh")
    mask = os.umask(0o022)
    os.umask(mask)
    assert stat.S_IMODE(staged.tmp.stat().st_mode) == 0o666 & ~mask  # not mkstemp's 0600
    staged.tmp.write_text("new")
    assert staged.commit() == target and target.read_text() == "new"
    assert os.listdir(target.parent) == ["walk.bvh"]


def test_a_kept_partial_never_replaces_a_file(tmp_path):
    target = tmp_path / "head.bap"
    kept = []
    for run in range(3):
        staged = Staged(target)
        staged.tmp.write_text(f"run {run}")
        kept.append(staged.keep())
    assert [p.name for p in kept] == ["head.partial.bap", "head.partial-2.bap",
                                      "head.partial-3.bap"]
    assert [p.read_text() for p in kept] == ["run 0", "run 1", "run 2"]
    assert not target.exists() and len(os.listdir(tmp_path)) == 3


def test_staged_files_commit_in_order_or_not_at_all(tmp_path):
    side, main = tmp_path / "scene.bin", tmp_path / "scene.gltf"
    main.write_text("the earlier gltf")
    with pytest.raises(KeyboardInterrupt), staged_files(side, main) as (tmp_side, tmp_main):
        tmp_side.write_bytes(b"blob")
        raise KeyboardInterrupt
    assert os.listdir(tmp_path) == ["scene.gltf"] and main.read_text() == "the earlier gltf"
    with pytest.raises(OutputError, match="scene.gltf: cannot write: No space left"), \
            staged_files(side, main):
        raise OSError(28, "No space left on device")
    assert os.listdir(tmp_path) == ["scene.gltf"]
    with staged_files(side, main) as (tmp_side, tmp_main):
        tmp_side.write_bytes(b"blob")
        tmp_main.write_text("new")
    assert side.read_bytes() == b"blob" and main.read_text() == "new"
    assert sorted(os.listdir(tmp_path)) == ["scene.bin", "scene.gltf"]


def test_a_staged_folder_moves_its_files_into_an_existing_one(tmp_path):
    frames = tmp_path / "frames"
    frames.mkdir()
    (frames / "frame_00000.png").write_text("old 0")
    (frames / "notes.txt").write_text("mine")
    staged = Staged(frames, folder=True)
    assert staged.tmp.parent == tmp_path and staged.tmp.name.startswith(".frames.")
    (staged.tmp / "frame_00000.png").write_text("new 0")
    (staged.tmp / "frame_00001.png").write_text("new 1")
    staged.commit()
    assert {p.name: p.read_text() for p in frames.iterdir()} == {
        "frame_00000.png": "new 0", "frame_00001.png": "new 1", "notes.txt": "mine"}
    assert os.listdir(tmp_path) == ["frames"]


def test_a_staged_writer_closes_commits_and_aborts(tmp_path):
    class Lines(StagedWriter):
        def __init__(self, path) -> None:
            super().__init__(path)
            self.file = open(self.temporary, "w")  # noqa: SIM115 - closed by _finish

        def _finish(self) -> None:
            self.file.close()

    target = tmp_path / "t.csv"
    target.write_text("earlier")
    with pytest.raises(RuntimeError), Lines(target) as w:
        w.file.write("half")
        raise RuntimeError("stopped")
    assert target.read_text() == "earlier" and os.listdir(tmp_path) == ["t.csv"]
    with Lines(target) as w:
        w.file.write("whole")
    assert target.read_text() == "whole" and os.listdir(tmp_path) == ["t.csv"]
