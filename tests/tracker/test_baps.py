import math

import numpy as np

from snhc.content.bap import by_name, read_bap
from snhc.tracker.baps import NBAPS_OUT, head_mask, head_values


def test_head_bap_numbers_come_from_the_table():
    mask = head_mask()
    assert np.flatnonzero(mask).tolist() == [by_name("skullbase_roll").number - 1,
                                             by_name("skullbase_torsion").number - 1] == [47, 48]


def test_signs_in_a_plain_camera_view():
    # a clockwise tilt on screen moves the top of the head to the user's left (image-right):
    # skullbase_roll is positive towards the right shoulder, so it is negative here
    v = head_values(math.radians(10.0), 0.0)
    assert v[47] == -17453  # docs/bap-files.md: 10 deg = 0.17453 rad = 17453 (1e-5 rad)
    # nose to image-left = towards the user's right = negative torsion (+ turns to +X, the left)
    assert head_values(0.0, math.radians(10.0))[48] == -17453


def test_mirrored_view_flips_left_and_right():
    v = head_values(math.radians(10.0), math.radians(-5.0), mirrored=True)
    assert v[47] == 17453 and v[48] == -8727


def test_impossible_angles_are_clamped():
    v = head_values(math.radians(170.0), math.radians(-200.0))
    assert abs(v[47]) == round(math.radians(60) * 1e5)
    assert abs(v[48]) == round(math.radians(70) * 1e5)


def test_written_values_read_back(tmp_path):
    from snhc.content.bap import BapWriter

    with BapWriter(tmp_path / "h.bap", "h", 15, NBAPS_OUT) as w:
        w.write_frame(3, head_values(0.1, -0.2), head_mask())
    clip = read_bap(tmp_path / "h.bap")
    assert clip.nbaps == 186 and clip.frame_numbers.tolist() == [3]
    assert clip.values[0, 47] == -10000 and clip.values[0, 48] == 20000
