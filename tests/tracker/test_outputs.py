"""Outputs are checked before anything is written: never the input, a folder, or a file
under a regular file."""

import pytest

from snhc.content.errors import OutputError
from snhc.tracker.outputs import Staged, check_outputs, partial_path


def test_the_partial_name_keeps_the_suffix(tmp_path):
    assert partial_path(tmp_path / "head.bap") == tmp_path / "head.partial.bap"
    assert partial_path(tmp_path / "dbg.mp4").suffix == ".mp4"


@pytest.mark.parametrize("make, message", [
    (lambda d: (d / "cap.mp4", [d / "cap.mp4"]), "is the input"),
    (lambda d: (d / "link.mp4", [d / "cap.mp4"]), "is the input"),  # a link to the input
    (lambda d: (d, []), "is a folder"),
    (lambda d: (d / "cap.mp4" / "x.bap", []), "is a file, not a folder"),
])
def test_bad_outputs_are_refused(tmp_path, make, message):
    (tmp_path / "cap.mp4").write_bytes(b"video")
    (tmp_path / "link.mp4").symlink_to(tmp_path / "cap.mp4")
    out, inputs = make(tmp_path)
    with pytest.raises(OutputError, match=message):
        check_outputs([out], inputs)
    assert (tmp_path / "cap.mp4").read_bytes() == b"video"


def test_the_same_file_twice_is_refused(tmp_path):
    with pytest.raises(OutputError, match="given twice"):
        check_outputs([tmp_path / "a.bap", tmp_path / "sub" / ".." / "a.bap"])


def test_a_new_folder_is_fine_and_made_only_when_staged(tmp_path):
    out = tmp_path / "new" / "deeper" / "h.bap"
    check_outputs([out])
    assert not (tmp_path / "new").exists()
    staged = Staged(out)
    staged.tmp.write_text("run")
    assert staged.commit() == out and out.read_text() == "run" and not staged.tmp.exists()
