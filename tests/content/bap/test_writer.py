"""The .bap writer: value-for-value round trips, streaming with flushes, interrupted runs."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.content.bap import BapWriter, read_bap, write_bap
from snhc.content.errors import SnhcError


@pytest.mark.parametrize("name", ["applause", "bof", "sad", "welcome"])
def test_epfl_samples_round_trip_value_for_value(data_file, tmp_path, name):
    original = read_bap(data_file(f"bap/epfl_1998/{name}.bap"))
    path = write_bap(original, tmp_path / f"{name}.bap")
    again = read_bap(path)
    assert (again.version, again.name, again.fps, again.nbaps) == (
        original.version, original.name, original.fps, original.nbaps)
    assert np.array_equal(again.frame_numbers, original.frame_numbers)
    assert np.array_equal(again.masks, original.masks)
    assert np.array_equal(again.values, original.values)
    assert again.diagnostics == []
    # and a file it wrote is written back byte for byte
    assert write_bap(again, tmp_path / "twice.bap").read_bytes() == path.read_bytes()


def test_the_raw_records_survive(data_file, tmp_path):
    """Not only the held state: each values line carries the same integers as the source."""
    src = data_file("bap/epfl_1998/welcome.bap")
    rows = [ln.split() for ln in src.read_text().splitlines() if ln.strip() and ln[0] != "#"]
    out = write_bap(read_bap(src), tmp_path / "w.bap")
    mine = [ln.split() for ln in out.read_text().splitlines() if ln.strip() and ln[0] != "#"]
    assert mine[1:] == rows[1:]
    assert mine[0][:3] == rows[0][:3]


def test_296_baps_write_as_version_3_2(tmp_path):
    path = tmp_path / "ext.bap"
    with BapWriter(path, "ext", 30, 296) as w:
        values = np.zeros(296, dtype=np.int64)
        values[[48, 295]] = [1234, -7]
        w.write_frame(0, values, values != 0)
    clip = read_bap(path)
    assert (clip.version, clip.nbaps, clip.diagnostics) == ("3.2", 296, [])
    assert clip.values[0, 48] == 1234 and clip.values[0, 295] == -7


def test_writer_flushes_each_frame_and_an_interrupted_file_reads(tmp_path):
    path = tmp_path / "live.bap"
    path.write_text("the earlier file")
    w = BapWriter(path, "head", 25.0, 186)
    for n in range(3):
        v = np.zeros(296)
        v[48] = 1000.4 * n  # floats are rounded to the file's integers
        w.write_frame(n, v, np.arange(296) == 48)
        clip = read_bap(w.temporary)  # as a reader following the staged file sees it
        assert clip.num_frames == n + 1 and clip.values[n, 48] == round(1000.4 * n)
        assert path.read_text() == "the earlier file"  # replaced only by a finished file
    assert [d.message for d in clip.diagnostics] == [
        "the header declares 0 frames; the file holds 3"]
    assert w.temporary.parent == tmp_path and w.temporary.name.startswith(".live.")
    w.close()
    final = read_bap(path)
    assert final.declared_frames == 3 and final.diagnostics == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["live.bap"]


def test_an_aborted_writer_leaves_the_earlier_file(tmp_path):
    path = tmp_path / "keep.bap"
    path.write_text("the earlier file")
    with pytest.raises(KeyboardInterrupt), BapWriter(path, "head", 25.0, 186) as w:
        w.write_frame(0, np.zeros(186, dtype=int))
        raise KeyboardInterrupt
    assert path.read_text() == "the earlier file"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.bap"]


def test_fractional_fps_round_trips(tmp_path):
    with BapWriter(tmp_path / "f.bap", "ntsc", 29.97, 186) as w:
        w.write_frame(0, np.zeros(186, dtype=int))
    assert read_bap(tmp_path / "f.bap").fps == 29.97


def test_writer_rejects_what_a_file_cannot_hold(tmp_path):
    with pytest.raises(SnhcError, match="one word"):
        BapWriter(tmp_path / "x.bap", "two words")
    with pytest.raises(SnhcError, match="186 or 296"):
        BapWriter(tmp_path / "x.bap", "n", 25, 169)
    with BapWriter(tmp_path / "x.bap", "n", 25, 186) as w:
        with pytest.raises(SnhcError, match="extension BAPs"):
            w.write_frame(0, np.ones(296), np.ones(296, dtype=bool))
        with pytest.raises(SnhcError, match="values"):
            w.write_frame(0, np.ones(100))
        # values no reader accepts are refused, not written as garbage (NaN cast to int64)
        for bad in (np.nan, np.inf, 1e12, -2**63):
            values = np.zeros(186, dtype=type(bad) if isinstance(bad, int) else float)
            values[31] = bad
            with pytest.raises(SnhcError, match="finite|more than 10 digits"):
                w.write_frame(0, values)
        with pytest.raises(SnhcError, match="frame number 12345678901 has more than 10 digits"):
            w.write_frame(12345678901, np.zeros(186))
        w.write_frame(1, np.full(186, -9999999999.4))  # the largest magnitude, rounded
    back = read_bap(tmp_path / "x.bap")
    assert back.frame_numbers.tolist() == [1] and (back.values[0, :186] == -9999999999).all()
    clip = read_bap(tmp_path / "x.bap")
    clip.values[0, 0] = 10**10
    with pytest.raises(SnhcError, match="BAP value 10000000000 has more than 10 digits"):
        write_bap(clip, tmp_path / "y.bap")


def test_comments_cannot_break_the_records(tmp_path):
    path = tmp_path / "c.bap"
    with BapWriter(path, "c", 25, 186, comments=("two\nlines", "tracked from cam 0")) as w:
        w.write_frame(0, np.zeros(186, dtype=int))
    text = path.read_text()
    assert text.startswith("# two lines\n# tracked from cam 0\n")
    assert read_bap(path).diagnostics == []


def test_a_sequence_name_is_made_from_any_file_name():
    from snhc.content.bap import sequence_name
    from snhc.content.bap.writer import _check_name

    assert sequence_name("my walk") == "my_walk" and sequence_name("#take1") == "take1"
    assert sequence_name(" a \t b\x1b[2J ") == "a_b_[2J" and sequence_name("##") == "bap"
    for text in ("my walk", "#take1", "\x00", ""):  # the writer takes what it makes
        assert _check_name(sequence_name(text)) == sequence_name(text)
