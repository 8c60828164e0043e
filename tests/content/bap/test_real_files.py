"""Every real .bap sample either reads or fails with the clear error; facts from the EPFL data."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.content.bap import by_name, iter_bap_frames, read_bap
from snhc.content.errors import ParseError

FOLDERS = ("bap/epfl_1998", "bap/vreng_2020", "bap/vreng_head")

# Found by running the reader over every file (see docs/bap-files.md): VREng's 2020 single-BAP
# sweeps whose first two mask lines have 188 and 184 tokens instead of 186.
SWEEPS = [*range(35, 38), *range(41, 51), *range(57, 60), *range(69, 170)]
NAMED = ["c1_roll", "c1_tilt", "c1_torsion", "c4_roll", "c4_tilt", "c4_torsion", "l1_roll",
         "l1_tilt", "l1_torsion", "l_pinky_flexion1", "l_pinky_flexion2", "l_pinky_flexion3",
         "l_pinky_pivotabduct", "l_pinky_twisting", "l_shoulder_twist", "l_wrist_flexion",
         "l_wrist_pivot", "l_wrist_twist", "r_elbow_twist", "r_shoulder_abduct",
         "r_shoulder_twist", "r_wrist_flexion", "r_wrist_pivot", "r_wrist_twist", "t1_roll",
         "t1_tilt", "t1_torsion", "t5_roll", "t5_tilt", "t5_torsion"]
MALFORMED = sorted(f"bap/vreng_2020/{n}.bap" for n in [*map(str, SWEEPS), *NAMED])


def all_bap_files(shared_data):
    return sorted(p for folder in FOLDERS for p in (shared_data / folder).glob("*.bap"))


def test_every_file_reads_or_fails_clearly(shared_data):
    files = all_bap_files(shared_data)
    assert len(files) > 250
    failed = []
    for path in files:
        try:
            clip = read_bap(path)
        except ParseError as exc:
            failed.append(path.relative_to(shared_data).as_posix())
            assert exc.file == str(path) and exc.line == 2
            assert "frame index 0 (frame number 0)" in exc.message
            assert "188 tokens; expected 186 or 296" in exc.message
            continue
        assert clip.nbaps in (186, 296) and clip.num_frames >= 1
    assert failed == MALFORMED


def test_the_malformed_sweeps_read_leniently(shared_data, data_file):
    for name in MALFORMED:  # every one: the 188-token line 2 and the 184-token line 4 skipped
        clip = read_bap(shared_data / name, lenient=True)
        assert clip.num_frames == 35 and clip.frame_numbers[0] == 2, name
        assert any(w.startswith("skipped 2 malformed frame(s) (lenient) at lines 2, 4;")
                   for w in (d.message for d in clip.diagnostics)), name
    clip = read_bap(data_file("bap/vreng_2020/c1_roll.bap"), lenient=True)
    assert clip.num_frames == 35  # 37 declared, the 188- and 184-token frames skipped
    # 48 in VREng's old numbering is C1_ROLL = standard skullbase_roll's slot
    assert clip.moving().tolist() == [48]


def test_face_animation_files_are_named_as_such(shared_data):
    faps = sorted((shared_data / "bap").glob("*/*.fap"))
    assert len(faps) > 20
    for path in faps:
        with pytest.raises(ParseError, match=r"68 tokens.* this is a \.fap \(face animation\)"):
            read_bap(path)


def test_bulk_and_streaming_readers_agree_on_every_readable_file(shared_data):
    for path in all_bap_files(shared_data):
        if path.relative_to(shared_data).as_posix() in MALFORMED:
            continue
        clip = read_bap(path)
        with open(path, encoding="latin-1") as f:
            frames = list(iter_bap_frames(f, file=str(path)))
        assert [fr.number for fr in frames] == clip.frame_numbers.tolist(), path
        values = np.array([fr.values for fr in frames]).reshape(-1, 296)
        assert np.array_equal(values, clip.values), path


def test_epfl_applause_first_frames(data_file):
    clip = read_bap(data_file("bap/epfl_1998/applause.bap"))
    assert (clip.version, clip.name, clip.fps, clip.num_frames) == ("3.1", "u_applause.TRK",
                                                                     30.0, 59)
    assert clip.nbaps == 186 and clip.diagnostics == []
    first = {int(n) + 1: int(clip.values[0, n]) for n in np.flatnonzero(clip.masks[0])}
    assert first == {32: -8726, 33: -8726, 38: 8726, 39: 8726}
    assert not clip.masks[1].any()
    assert np.array_equal(clip.values[1], clip.values[0])  # an empty mask holds everything
    # positive elbow flexion brings the forearms up to clap: left 5..79.3, right 5..95.4 degrees
    deg = np.degrees(clip.si_values())
    left, right = (deg[:, by_name(n).number - 1] for n in ("l_elbow_flexion", "r_elbow_flexion"))
    assert left.min() == pytest.approx(5.0, abs=0.01)
    assert left.max() == pytest.approx(79.31, abs=0.01)
    assert right.max() == pytest.approx(95.40, abs=0.01)


def test_epfl_sad_head_hangs_and_shoulders_mirror(data_file):
    clip = read_bap(data_file("bap/epfl_1998/sad.bap"))
    deg = np.degrees(clip.si_values())
    assert deg[:, by_name("vc4_tilt").number - 1].min() == pytest.approx(-31, abs=0.5)
    left = deg[:, by_name("l_shoulder_abduct").number - 1]
    right = deg[:, by_name("r_shoulder_abduct").number - 1]
    assert np.allclose(left, -right, atol=0.05) and left.max() == pytest.approx(10, abs=0.05)


def test_vreng_sit_in_its_own_unit_and_numbering(data_file):
    path = data_file("bap/vreng_2020/sit.bap")
    plain = read_bap(path)
    assert any("unit='vreng'" in w for w in (d.message for d in plain.diagnostics))
    assert any("layout='vreng-old'" in w for w in (d.message for d in plain.diagnostics))
    clip = read_bap(path, unit="vreng", layout="vreng-old")
    hips = np.degrees(clip.si_values()[:, by_name("l_hip_flexion").number - 1])
    assert np.abs(hips).max() == pytest.approx(90.0, abs=0.1)  # sitting: 90 degree hips
    assert set(clip.moving()) & {181, 182}  # root translations moved from 170/171
    assert not set(clip.moving()) & set(range(170, 176))
    assert clip.diagnostics == []


def test_vreng_2024_sit_is_already_renumbered(data_file):
    clip = read_bap(data_file("bap/vreng_head/sit.bap"))
    assert clip.nbaps == 186 and set(clip.moving()) & {181, 182}
    assert not any("layout" in w for w in (d.message for d in clip.diagnostics))
    assert any("unit='vreng'" in w for w in (d.message for d in clip.diagnostics))


def test_streaming_applies_the_same_options(data_file):
    path = data_file("bap/vreng_2020/sit.bap")
    clip = read_bap(path, unit="vreng", layout="vreng-old")
    with open(path, encoding="latin-1") as f:
        frames = list(iter_bap_frames(f, unit="vreng", layout="vreng-old"))
    assert np.array_equal(np.array([fr.values for fr in frames]), clip.values)
    assert np.array_equal(np.array([fr.mask for fr in frames]), clip.masks)


def test_the_vreng_unit_on_a_3_1_file_is_flagged(data_file):
    clip = read_bap(data_file("bap/epfl_1998/applause.bap"), unit="vreng")
    assert any("unit='vreng' is VREng's unit for 3.2 files" in d.message
               for d in clip.diagnostics)


@pytest.mark.slow
def test_vreng_sweeps_are_flagged_as_its_old_numbering(shared_data):
    """VREng's 2020 single-BAP sweeps, named 'N.bap' in their header, move only position N;
    from 48 on that is VREng's pre-2024 numbering, as the named sweeps show: read with
    layout='vreng-old', c1_roll.bap moves vc1_roll, l1_tilt.bap vl1_tilt, and so on."""
    named = 0
    for path in sorted((shared_data / "bap" / "vreng_2020").glob("*.bap")):
        clip = read_bap(path, lenient=True)
        flagged = any("single-BAP test sweeps" in w for w in (d.message for d in clip.diagnostics))
        number = int(clip.name[:-4]) if clip.name[:-4].isdigit() else 0
        assert flagged == (number >= 48 and clip.moving().tolist() == [number]), path.name
        if not flagged:
            continue
        old = read_bap(path, lenient=True, layout="vreng-old")
        assert not any("single-BAP test sweeps" in w for w in (d.message for d in old.diagnostics))
        if not path.stem.isdigit() and path.stem != "l_pinky_pivotabduct":  # a VREng-only name
            assert old.moving().tolist() == [by_name(path.stem).number], path.name
            named += 1
    assert named == 19
    clip = read_bap(shared_data / "bap" / "vreng_2020" / "c1_roll.bap", lenient=True)
    assert any("position 48 is vc1_roll; if so, read it with layout='vreng-old'" in w
               for w in (d.message for d in clip.diagnostics))
