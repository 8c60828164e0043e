import cv2
import numpy as np
import pytest
import torch

from snhc.tracker.head import find_neck, measure_head


def head_and_shoulders(roll_deg: float, size=(160, 120), scale: float = 1.0) -> np.ndarray:
    """A silhouette: round head, neck, shoulders, rolled clockwise about the neck base."""
    w, h = size
    s = scale * w / 160
    img = np.zeros((h, w), np.uint8)
    cx, neck_y = w / 2, 0.62 * h

    def p(x: float, y: float) -> tuple[int, int]:
        return int(x), int(y)

    cv2.ellipse(img, p(cx, neck_y - 30 * s), p(18 * s, 23 * s), 0, 0, 360, 1, -1)  # head
    cv2.rectangle(img, p(cx - 8 * s, neck_y - 12 * s), p(cx + 8 * s, neck_y + 6 * s), 1, -1)
    cv2.ellipse(img, p(cx, neck_y + 40 * s), p(55 * s, 36 * s), 0, 0, 360, 1, -1)  # shoulders
    pivot = (cx, neck_y + 4 * s)
    m = cv2.getRotationMatrix2D(pivot, -roll_deg, 1.0)  # OpenCV: positive = counter-clockwise
    return cv2.warpAffine(img, m, (w, h), flags=cv2.INTER_NEAREST)


def test_neck_is_the_narrowest_row_between_chin_and_shoulders():
    mask = head_and_shoulders(0.0)
    top, neck, fallback = find_neck(torch.from_numpy(mask.sum(1)[None].astype(np.float64)))
    assert not fallback.item()
    assert top.item() == pytest.approx(74 - 30 - 23, abs=2)
    assert 74 - 12 <= neck.item() <= 74 + 6  # inside the drawn neck


@pytest.mark.parametrize("size", [(160, 120), (640, 480)])
def test_roll_of_a_synthetic_head(size):
    rolls = [-30.0, -12.0, 0.0, 8.0, 25.0]
    masks = np.stack([head_and_shoulders(r, size) for r in rolls]).astype(np.float32)
    head = measure_head(torch.from_numpy(masks))
    got = np.degrees(head.roll.numpy())
    assert np.abs(got - rolls).max() < 1.5, got
    # the head centroid sits on the drawn head, the neck point below it
    for k in range(len(rolls)):
        x, y = int(round(head.cx[k].item())), int(round(head.cy[k].item()))
        assert masks[k, y, x] == 1
        assert head.neck_y[k].item() > head.cy[k].item()
    # a symmetric head has left and right widths equal about its centroid
    assert head.ratio.numpy() == pytest.approx(1.0, abs=0.03)


def test_a_chin_shifted_to_image_left_gives_a_ratio_above_one():
    # A head turning its nose to image-left brings the jaw (narrow rows) to the left of the
    # cranium (wide rows): the rows' extents then reach further left of the area centroid.
    ratios = []
    for chin_dx in (-6, 0, 6):
        mask = head_and_shoulders(0.0)
        mask[:66] = 0
        cv2.ellipse(mask, (80, 40), (18, 17), 0, 0, 360, 1, -1)  # cranium
        cv2.ellipse(mask, (80 + chin_dx, 54), (12, 12), 0, 0, 360, 1, -1)  # jaw
        cv2.rectangle(mask, (73, 60), (87, 80), 1, -1)
        head = measure_head(torch.from_numpy(mask[None].astype(np.float32)))
        ratios.append(head.ratio.item())
    assert ratios[0] > 1.01 and ratios[2] < 0.99
    assert ratios[1] == pytest.approx(1.0, abs=0.01)
