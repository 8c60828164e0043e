"""The face method's detector on real frames: the crop detector scans one scale of dlib's
pyramid and finds what the whole pyramid finds at that scale; the mouth's place in the crop."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("dlib")

import cv2  # noqa: E402

from snhc.tracker import face_detect  # noqa: E402
from snhc.tracker.capture import VideoSource  # noqa: E402

CAPTURE4 = "video/headtrackr/capture4.mp4"


@pytest.fixture(scope="module")
def crops(shared_data) -> list[np.ndarray]:
    """Upright crops of capture4's first 32 frames around where the face is on the first (he
    moves out of that place after them), cut as `locate_face` cuts them."""
    src = VideoSource(shared_data / CAPTURE4, (320, 240))
    frames = src.read_batch(32)
    src.close()
    box = face_detect.detect_face(frames[0].image)
    assert box is not None
    (cx, cy), zoom = box.centre, face_detect.CROP_FACE / box.width
    side = round(face_detect.CROP_SIDE * face_detect.CROP_FACE)
    m = cv2.getRotationMatrix2D((cx, cy), 0.0, zoom)
    m[:, 2] += np.array([side / 2 - cx, side / 2 - cy])
    return [cv2.warpAffine(cv2.cvtColor(f.image, cv2.COLOR_BGR2GRAY), m, (side, side),
                           flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
            for f in frames]


def boxes(detector, crop: np.ndarray) -> list[tuple[int, int, int, int]]:
    found, _, _ = detector.run(crop, 0, face_detect.CROP_SCORE)
    return [(r.left(), r.top(), r.right(), r.bottom()) for r in found]


def test_the_crop_detector_finds_the_whole_pyramids_boxes_at_its_scale(crops):
    one, full = face_detect._crop_detector(), face_detect._detector()
    assert one is not full  # the installed dlib's saved form was recognised and changed
    for crop in crops:
        found = boxes(one, crop)
        assert len(found) == 1  # one face, at the scale the crop is cut for
        x0, y0, x1, y1 = found[0]
        assert abs((x1 - x0) - face_detect.CROP_FACE) < 8
        assert found[0] in boxes(full, crop)  # the same box, without the smaller levels


def test_an_unknown_saved_form_keeps_the_whole_pyramid(monkeypatch):
    monkeypatch.setattr(face_detect, "_SAVED_HEAD", b"\x01\x07")
    face_detect._crop_detector.cache_clear()
    try:
        assert face_detect._crop_detector() is face_detect._detector()
    finally:
        face_detect._crop_detector.cache_clear()


def test_the_mouth_lies_under_the_boxs_centre(crops):
    one = face_detect._crop_detector()
    for crop in crops[::8]:
        (r,), _, _ = one.run(crop, 0, face_detect.CROP_SCORE)
        bx, by = (r.left() + r.right() + 1) / 2, (r.top() + r.bottom() + 1) / 2
        mouth = face_detect._mouth(crop, bx, by)
        assert 0.3 < mouth < 0.5  # the band is 0.2-0.6 face widths under the centre
    flat = np.full_like(crops[0], 128)
    assert math.isnan(face_detect._mouth(flat, 60.0, 50.0))  # nothing darker than the band


@pytest.mark.parametrize("depth", [0.3, 0.4, 0.5])
def test_the_mouth_measure_finds_a_dark_line_where_it_is(depth):
    side, face = round(face_detect.CROP_SIDE * face_detect.CROP_FACE), face_detect.CROP_FACE
    crop = np.full((side, side), 150, np.uint8)
    bx, by = side / 2, 40.0
    row = round(by + depth * face)
    crop[row - 1 : row + 2, 30:90] = 60  # the lips' line, three rows
    assert face_detect._mouth(crop, bx, by) == pytest.approx((row - by) / face, abs=1e-6)


def test_a_mouth_band_cut_by_the_crop_is_not_measured():
    side = round(face_detect.CROP_SIDE * face_detect.CROP_FACE)
    crop = np.full((side, side), 150, np.uint8)
    crop[-3:, :] = 60
    assert math.isnan(face_detect._mouth(crop, side / 2, side - 30.0))  # the band reaches out
