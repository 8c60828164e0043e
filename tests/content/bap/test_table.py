"""The BAP table: numbering, names, axes and units as the MPEG-4 sources give them."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from snhc.content.bap import BAPS, LAYOUTS, NUM_BAPS, NUM_STANDARD, UNIT_SI, by_name
from snhc.content.bap.generate_tables import AXIS_OVERRIDES


def test_296_baps_numbered_in_order():
    assert NUM_BAPS == 296 and NUM_STANDARD == 186
    assert len(BAPS) == 296
    assert [b.number for b in BAPS] == list(range(1, 297))
    assert BAPS[0].name == "sacroiliac_tilt"
    assert BAPS[185].name == "HumanoidRoot_rt_body_tilt"
    assert BAPS[186].name == "extensionBap187" and BAPS[-1].name == "extensionBap296"


def test_kinds_and_units():
    kinds = [b.kind for b in BAPS]
    assert kinds.count("rotation") == 183
    assert [b.number for b in BAPS if b.kind == "translation"] == [181, 182, 183]
    assert all(b.kind == "extension" and b.joint is None for b in BAPS[186:])
    assert UNIT_SI.shape == (296,)
    assert UNIT_SI[0] == 1e-5 and UNIT_SI[180] == 1e-3 and UNIT_SI[183] == 1e-5
    # 8726 in 1e-5 rad is the EPFL files' 5 degrees.
    assert np.degrees(8726 * UNIT_SI[31]) == pytest.approx(5.0, abs=1e-3)


def test_axes_are_signed_unit_vectors_in_the_body_frame():
    for b in BAPS[:NUM_STANDARD]:
        assert np.linalg.norm(b.axis) == pytest.approx(1.0), b.name
    for b in BAPS[NUM_STANDARD:]:
        assert not b.axis.any()
    # Visage BAPRotationAxis: tilt -X, torsion +Y, roll +Z, flexion -X, abduct +Z, twisting -Y.
    assert by_name("skullbase_tilt").axis.tolist() == [-1, 0, 0]
    assert by_name("skullbase_torsion").axis.tolist() == [0, 1, 0]
    assert by_name("skullbase_roll").axis.tolist() == [0, 0, 1]
    assert by_name("r_shoulder_abduct").axis.tolist() == [0, 0, 1]
    assert by_name("l_elbow_twisting").axis.tolist() == [0, -1, 0]
    assert by_name("l_wrist_flexion").axis.tolist() == [0, 0, -1]
    assert by_name("HumanoidRoot_tr_vertical").axis.tolist() == [0, 1, 0]
    assert by_name("HumanoidRoot_tr_lateral").axis.tolist() == [1, 0, 0]
    with pytest.raises(ValueError):
        BAPS[0].axis[0] = 1.0  # shared facts are read-only


def test_joints_dofs_groups_bqp():
    b = by_name("r_shoulder_flexion")
    assert (b.number, b.joint, b.dof, b.group, b.group_name, b.bqp) == (
        33, "r_shoulder", "flexion", 7, "right arm 1", 64)
    assert by_name("l_pinky0_flexion").bqp == 512
    assert {b.group for b in BAPS[186:]} == {20, 21, 22, 23, 24}
    assert {b.group for b in BAPS} == set(range(1, 25))
    assert by_name("vc4_tilt").joint == "vc4"
    assert "rt_body_tilt" in by_name("HumanoidRoot_rt_body_tilt").name
    assert "unverified" in by_name("HumanoidRoot_rt_body_tilt").notes


@pytest.mark.parametrize(
    "spelling, number",
    [
        ("pelvic_tilt", 1),  # EPFL 1998 comments / N2068
        ("Pelvic_torsion", 2),
        ("PELVIC_ROLL", 3),  # VREng macro
        ("vc1roll", 51),  # GPAC
        ("C1_ROLL", 51),  # VREng
        ("l_clav_abduct", 24),  # old sternoclavicular name
        ("r_scap_rotate", 31),
        ("l_shoulder_twist", 36),  # VREng sweep file name
        ("r-ankle_twist", 17),
        ("l4roll", 117),  # N2068
        ("HumanoidRoot_rt_turn", 184),
        ("extensionBap200", 200),
    ],
)
def test_alternative_spellings(spelling, number):
    assert by_name(spelling).number == number


def test_unknown_name():
    with pytest.raises(KeyError, match="nose_wiggle"):
        by_name("nose_wiggle")


def test_legacy_layouts_map_onto_distinct_standard_baps():
    assert set(LAYOUTS) == {"n2068", "vreng-old"}
    for layout in LAYOUTS.values():
        assert layout.size == 175
        assert len(set(layout.to_standard.values())) == 175
        assert all(layout.to_standard[i] == i for i in range(1, 48))
        assert [layout.to_standard[i] for i in range(170, 176)] == list(range(181, 187))
    assert LAYOUTS["vreng-old"].to_standard[48] == 51  # C1_ROLL: standard minus 3
    assert LAYOUTS["vreng-old"].to_standard[119] == 122
    assert BAPS[LAYOUTS["n2068"].to_standard[48] - 1].name == "l_pinky1_flexion"


def test_layout_conversion_moves_values_and_masks():
    values = np.zeros((2, 296), dtype=np.int64)
    masks = np.zeros((2, 296), dtype=bool)
    values[1, 170 - 1], masks[1, 170 - 1] = 500, True  # VREng-old TR_VERTICAL
    values[1, 200 - 1], masks[1, 200 - 1] = 9, True  # no meaning in a 175-slot layout
    v, m = LAYOUTS["vreng-old"].convert(values, masks)
    assert v[1, 181 - 1] == 500 and m[1, 181 - 1]
    assert v.sum() == 500 and m.sum() == 1


def test_committed_table_matches_the_research_table(shared_data):
    """The package's table is the research table, column for column (no drift)."""
    with open(shared_data / "spec" / "bap_table.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for row, b in zip(rows, BAPS, strict=True):
        assert int(row["number"]) == b.number and row["name"] == b.name
        assert row["bqp_standard"] == str(b.bqp) and row["bap_group"] == str(b.group)
        if b.kind == "rotation":
            sign = -1 if row["visage_axis"][0] == "-" else 1
            if str(b.number) in AXIS_OVERRIDES:  # real data overrules Visage here (documented)
                sign = -sign
            assert b.axis["XYZ".index(row["visage_axis"][1])] == sign


def test_rt_body_tilt_turns_about_minus_x_like_every_other_tilt():
    """EPFL curious.bap (not in ../shared/data; philippedax/vreng@93ec3365) sets
    rt_body_tilt = -sacroiliac_tilt in every frame: the legs stay put only if both turn about
    the same axis. tests/engine/pose/test_pose_fk.py checks the pose this gives."""
    assert set(AXIS_OVERRIDES) == {"186"}
    assert by_name("HumanoidRoot_rt_body_tilt").axis.tolist() == [-1, 0, 0]
    assert by_name("sacroiliac_tilt").axis.tolist() == [-1, 0, 0]
    assert {tuple(b.axis) for b in BAPS if b.dof == "tilt"} == {(-1.0, 0.0, 0.0)}
