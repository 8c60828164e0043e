"""Outputs are checked before anything is written: never the input, a folder, a file under a
regular file, or a name whose suffix is not the output's format."""

import pytest

from snhc.content.errors import OutputError
from snhc.tracker.outputs import check_outputs


@pytest.mark.parametrize("make, message", [
    (lambda d: dict(out=d / "cap.mp4"), "is the input"),
    (lambda d: dict(out=d / "link.mp4"), "is the input"),  # a link to the input
    (lambda d: dict(out=d / "hard.mp4"), "is the input .*cap.mp4 under another name"),
    (lambda d: dict(out=d), "is a folder"),
    (lambda d: dict(out=d / "cap.mp4" / "x.bap"), "is a file, not a folder"),
    (lambda d: dict(out=d / "head.txt"), "a BAP file ends with .bap"),
    (lambda d: dict(csv=d / "t.txt"), "the measurement table ends with .csv"),
    (lambda d: dict(debug_video=d / "dbg.avi"), "give a .mp4, a .gif or a folder"),
])
def test_bad_outputs_are_refused(tmp_path, make, message):
    (tmp_path / "cap.mp4").write_bytes(b"video")
    (tmp_path / "link.mp4").symlink_to(tmp_path / "cap.mp4")
    (tmp_path / "hard.mp4").hardlink_to(tmp_path / "cap.mp4")
    with pytest.raises(OutputError, match=message):
        check_outputs(**make(tmp_path), inputs=[tmp_path / "cap.mp4"])
    assert (tmp_path / "cap.mp4").read_bytes() == b"video"


def test_the_same_file_twice_is_refused(tmp_path):
    with pytest.raises(OutputError, match="given twice"):
        check_outputs(out=tmp_path / "a.bap", csv=tmp_path / "sub" / ".." / "a.bap")


def test_a_new_folder_is_fine_and_made_only_when_staged(tmp_path):
    from snhc.content.outputs import Staged

    out = tmp_path / "new" / "deeper" / "h.bap"
    check_outputs(out=out)
    assert not (tmp_path / "new").exists()
    staged = Staged(out)
    staged.tmp.write_text("run")
    assert staged.commit() == out and out.read_text() == "run" and not staged.tmp.exists()
