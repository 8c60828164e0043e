import math

import cv2
import numpy as np
import pytest
import torch

from snhc.tracker.moments import moments_from_rows, power_table, row_table, shape_from_moments


def _ellipse(angle_deg: float, size=(160, 120)) -> np.ndarray:
    img = np.zeros(size[::-1], np.uint8)
    cv2.ellipse(img, (83, 57), (12, 30), angle_deg, 0, 360, 1, -1)
    return img


def _shape(masks: np.ndarray):
    h, w = masks.shape[1:]
    m = torch.from_numpy(masks.astype(np.float32))
    return moments_from_rows(row_table(m, power_table(w)), power_table(h))


def test_six_moments_match_opencv():
    masks = np.stack([_ellipse(a) for a in (0, 25, -40)])
    m = _shape(masks).numpy()
    for mask, mine in zip(masks, m, strict=True):
        ref = cv2.moments(mask, binaryImage=True)
        for key, (p, q) in {"m00": (0, 0), "m10": (1, 0), "m01": (0, 1), "m11": (1, 1),
                            "m20": (2, 0), "m02": (0, 2)}.items():
            assert mine[p, q] == pytest.approx(ref[key], rel=1e-6)


@pytest.mark.parametrize("angle", [-35.0, -10.0, 0.0, 15.0, 40.0])
def test_orientation_and_roll_of_a_tilted_ellipse(angle):
    # cv2.ellipse's angle turns the first axis (12 px, along x) clockwise on screen; the long
    # axis starts vertical, so the shape leans clockwise by `angle`
    shape = shape_from_moments(_shape(_ellipse(angle)[None]))
    assert shape.cx.item() == pytest.approx(83, abs=0.05)
    assert shape.cy.item() == pytest.approx(57, abs=0.05)
    assert math.degrees(shape.roll.item()) == pytest.approx(angle, abs=0.5)
    assert math.degrees(shape.theta.item()) % 180 == pytest.approx((angle + 90) % 180, abs=0.5)


def test_empty_mask_has_no_centroid():
    shape = shape_from_moments(_shape(np.zeros((1, 10, 10), np.uint8)))
    assert shape.area.item() == 0 and math.isnan(shape.cx.item())
