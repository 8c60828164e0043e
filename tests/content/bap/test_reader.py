"""The .bap reader on small hand-made files: the robust rule, errors, options, streaming."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.content.bap import by_name, iter_bap_frames, read_bap
from snhc.content.errors import ParseError, SnhcError


def mask(n: int, *on: int) -> str:
    """A mask line of n tokens with the given 1-based BAP numbers set."""
    bits = ["0"] * n
    for b in on:
        bits[b - 1] = "1"
    return " ".join(bits)


def write(tmp_path, *lines: str, name: str = "t.bap"):
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture
def good(tmp_path):
    return write(
        tmp_path,
        "# a comment before the header",
        "",
        "3.1 wave.TRK 12.5 3",
        mask(186, 35, 39),
        "0 -8726 17453",
        "   # a comment between frames, and a blank line",
        "",
        mask(186),
        "1",
        mask(186, 39, 186),
        "2 1000 -5",
    )


def test_comments_blank_lines_fractional_fps_and_held_values(good):
    clip = read_bap(good)
    assert (clip.version, clip.name, clip.fps, clip.nbaps) == ("3.1", "wave.TRK", 12.5, 186)
    assert clip.frame_numbers.tolist() == [0, 1, 2]
    assert clip.values.shape == (3, 296) and clip.values.dtype == np.int64
    assert clip.masks.shape == (3, 296) and clip.masks.dtype == bool
    # frame 1 masks nothing: everything holds; frame 2 changes 39 and 186, 35 holds.
    assert clip.values[:, 35 - 1].tolist() == [-8726, -8726, -8726]
    assert clip.values[:, 39 - 1].tolist() == [17453, 17453, 1000]
    assert clip.values[:, 186 - 1].tolist() == [0, 0, -5]
    assert clip.masks.sum(axis=1).tolist() == [2, 0, 2]
    assert clip.duration == pytest.approx(3 / 12.5)
    assert clip.diagnostics == []
    assert clip.si_values()[0, 35 - 1] == pytest.approx(-0.08726)
    assert clip.moving().tolist() == [35, 39, 186]


def test_296_token_masks_carry_extension_baps(tmp_path):
    path = write(tmp_path, "# x", "3.2 ext 25 1", mask(296, 50, 296), "7 -100 42")
    clip = read_bap(path)
    assert clip.nbaps == 296 and clip.frame_numbers.tolist() == [7]
    assert clip.values[0, 50 - 1] == -100 and clip.values[0, 296 - 1] == 42


def test_mask_length_is_counted_not_taken_from_the_version(tmp_path):
    path = write(tmp_path, "# x", "3.2 v 10 1", mask(186, 1), "0 5")
    assert read_bap(path).nbaps == 186


@pytest.mark.parametrize(
    "lines, line, column, words",
    [
        (["3.1 s 10 2", mask(186, 1), "0 5", mask(184, 1), "1 6"], 4, 1,
         ["frame index 1 (frame number 1)", "184 tokens", "186 or 296"]),
        (["3.1 s 10 2", mask(186, 1), "0 5", mask(188, 1), "1 6"], 4, 1, ["188 tokens"]),
        (["3.1 s 10 1", mask(186, 1, 2), "0 5"], 3, 1,
         ["frame index 0 (frame number 0)", "1 values", "selects 2"]),
        (["3.1 s 10 1", mask(186, 1, 2), "0 5 1.5"], 3, 5, ["value '1.5' is not an integer"]),
        (["3.1 s 10 1", mask(186, 1), "x 5"], 3, 1, ["frame number 'x' is not an integer"]),
        # beyond int64 np.fromstring would saturate it silently; 32-bit values have <= 10 digits
        (["3.1 s 10 1", mask(186, 1), "0 99999999999999999999999"], 3, 3,
         ["value '99999999999999999999999' has more than 10 digits: not a BAP value"]),
        (["3.1 s 10 1", mask(186, 1), "0 -12345678901"], 3, 3, ["'-12345678901' has more than"]),
        (["3.1 s 10 1", mask(186, 1), "12345678901 5"], 3, 1,
         ["frame number '12345678901' has more than 10 digits"]),
        (["2.1 face 10 1", mask(68, 1), "0 5"], 2, 1,
         ["68 tokens", "with version 2.1 this is a .fap (face animation) file"]),
        (["3.1 s 10 2", mask(186, 1), "0 5", mask(186, 1)], 4, 1,
         ["truncated", "frame index 1", "no values line"]),
        (["3.1 s 10 2", mask(186, 1), "0 5", mask(296, 1), "1 6"], 4, 1,
         ["296 tokens", "earlier frames have 186"]),
        (["3.1 s 10 1", mask(186, 1).replace("0", "2", 1), "0 5"], 2, 3, ["'2' is not 0 or 1"]),
        (["3.1 s 10 2", mask(186, 1), mask(186, 1), "1 6"], 2, 1,
         ["frame index 0", "no values line", "line 3 is another mask"]),
        (["3.1 s ten 1"], 1, 7, ["frame rate 'ten'"]),
        (["3.1 s 10"], 1, 1, ["version name fps nframes"]),
        (["# only a comment"], 1, 0, ["no header"]),
    ],
)
def test_malformed_input_names_the_line_and_frame(tmp_path, lines, line, column, words):
    path = write(tmp_path, *lines)
    with pytest.raises(ParseError) as err:
        read_bap(path)
    assert (err.value.file, err.value.line, err.value.column) == (str(path), line, column)
    for w in words:
        assert w in err.value.message


def test_lenient_skips_bad_frames_and_counts_them(tmp_path):
    path = write(tmp_path, "3.1 s 10 4", mask(186, 1), "0 5", mask(184, 1), "1 6",
                 mask(186, 2), "2 7 8", mask(186, 2), "3 9")
    with pytest.raises(ParseError):
        read_bap(path)
    clip = read_bap(path, lenient=True)
    assert clip.frame_numbers.tolist() == [0, 3]
    assert clip.values[:, 0].tolist() == [5, 5]  # the skipped frame 1 changed nothing
    assert clip.values[:, 1].tolist() == [0, 9]
    assert any("skipped 2 malformed frame(s) (lenient) at lines 4, 7;" in w
               for w in (d.message for d in clip.diagnostics))
    assert any("184 tokens" in w for w in (d.message for d in clip.diagnostics))


def test_lenient_resynchronises_after_a_lost_values_line(tmp_path):
    path = write(tmp_path, "3.1 s 10 3", mask(186, 1), "0 5", mask(186, 1),
                 mask(186, 1), "2 7")
    clip = read_bap(path, lenient=True)
    assert clip.frame_numbers.tolist() == [0, 2]
    assert clip.values[:, 0].tolist() == [5, 7]


def test_header_count_need_not_match_but_is_reported(tmp_path):
    clip = read_bap(write(tmp_path, "3.1 s 10 0", mask(186, 1), "0 5"))
    assert clip.num_frames == 1 and clip.declared_frames == 0
    assert [d.message for d in clip.diagnostics] == [
        "the header declares 0 frames; the file holds 1"]


def test_streaming_matches_the_bulk_reader(good):
    clip = read_bap(good)
    stream = iter_bap_frames(good.read_text().splitlines(), file=str(good))
    frames = list(stream)
    assert stream.header.fps == 12.5 and stream.nbaps == 186
    assert [f.number for f in frames] == clip.frame_numbers.tolist()
    assert np.array_equal(np.array([f.values for f in frames]), clip.values)
    assert np.array_equal(np.array([f.mask for f in frames]), clip.masks)


def test_streaming_yields_each_frame_as_soon_as_its_lines_arrive():
    produced: list[str] = []

    def live():
        for line in ["3.2 live 25 0", mask(296, 49), "0 100", mask(296, 49), "1 200"]:
            produced.append(line)
            yield line

    stream = iter_bap_frames(live())
    first = next(stream)
    assert first.number == 0 and first.values[48] == 100
    assert len(produced) == 3  # the second frame has not been read yet
    assert next(stream).values[48] == 200


def test_vreng_unit_option_converts_to_standard(tmp_path):
    # VREng's 3.2 unit: 1e5 = 180 degrees. 50000 is 90 degrees; 2777 is 5 degrees.
    path = write(tmp_path, "3.2 sit 10 1", mask(296, 4, 181), "0 50000 300")
    assert any("unit='vreng'" in w for w in (d.message for d in read_bap(path).diagnostics))
    clip = read_bap(path, unit="vreng")
    assert np.degrees(clip.si_values()[0, 3]) == pytest.approx(90.0, abs=1e-3)
    assert clip.values[0, 181 - 1] == 1000  # VREng /300 -> 1000 mm
    assert not any("unit='vreng'" in w for w in (d.message for d in clip.diagnostics))


def test_vreng_old_layout_option_renumbers(tmp_path):
    # VREng-old: TR_VERTICAL at 170, C1_ROLL at 48.
    path = write(tmp_path, "3.1 old 10 1", mask(186, 48, 170), "0 111 -250")
    assert any("layout='vreng-old'" in w for w in (d.message for d in read_bap(path).diagnostics))
    clip = read_bap(path, layout="vreng-old")
    assert clip.values[0, by_name("vc1_roll").number - 1] == 111
    assert clip.values[0, by_name("HumanoidRoot_tr_vertical").number - 1] == -250
    assert clip.masks[0].sum() == 2


def test_bad_options_are_rejected(good):
    with pytest.raises(ValueError, match="unit"):
        read_bap(good, unit="degrees")
    with pytest.raises(ValueError, match="layout"):
        read_bap(good, layout="mine")


def test_a_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(SnhcError, match="cannot read"):
        read_bap(tmp_path / "nope.bap")


def test_irregular_spacing_reads_like_single_spacing(tmp_path):
    """Tabs, runs of blanks and explicit '+' signs take the general bulk path; same result."""
    spaced = mask(186, 3, 40).replace(" ", " \t ", 7)
    path = write(tmp_path, "3.1\tmessy  10 2", spaced, "0\t+12   -34", mask(186, 3), " 1 -0 ")
    clip = read_bap(path)
    assert clip.values[:, 3 - 1].tolist() == [12, 0]
    assert clip.values[:, 40 - 1].tolist() == [-34, -34]
    frames = list(iter_bap_frames(path.read_text().splitlines()))
    assert np.array_equal(np.array([f.values for f in frames]), clip.values)


def test_n2068_layout_option_renumbers(tmp_path):
    # N2068: 48 is l_pinky1_flexion (fingers 48-97), 98 is c1roll, 170 is the root's vertical
    path = write(tmp_path, "3.1 draft 10 1", mask(186, 48, 98, 170), "0 1 2 3")
    clip = read_bap(path, layout="n2068")
    moved = {int(n): int(clip.values[0, n - 1]) for n in clip.moving()}
    assert moved == {by_name("l_pinky1_flexion").number: 1, by_name("vc1_roll").number: 2,
                     by_name("HumanoidRoot_tr_vertical").number: 3}


def test_values_of_ten_digits_read(tmp_path):
    path = write(tmp_path, "3.1 s 10 1", mask(186, 1, 2, 3, 4),
                 "0 2147483647 -2147483648 +9999999999 -000000000007")
    clip = read_bap(path)
    assert clip.values[0, :4].tolist() == [2147483647, -2147483648, 9999999999, -7]
    with open(path) as f:
        assert list(iter_bap_frames(f))[0].values[:4].tolist() == clip.values[0, :4].tolist()


@pytest.mark.parametrize("encode", [
    lambda t: b"\xef\xbb\xbf" + t.encode(),  # UTF-8 byte order mark
    lambda t: t.replace("\n", "\r\n").encode(),  # Windows line ends
])
def test_byte_order_mark_and_crlf(tmp_path, encode):
    text = "\n".join(["3.1 s 10 1", mask(186, 1), "0 5"]) + "\n"
    path = tmp_path / "t.bap"
    path.write_bytes(encode(text))
    clip = read_bap(path)
    assert (clip.version, clip.diagnostics, clip.values[0, 0]) == ("3.1", [], 5)
    with open(path, encoding="utf-8") as f:  # a decoded BOM on a stream
        frames = iter_bap_frames(f)
        assert next(frames).values[0] == 5 and frames.header.version == "3.1"
