"""The face method's detector on real frames: the whole-frame search finds a face cut by the
frame's edge and a small face; the crop detector scans one scale of dlib's pyramid, finds what
the whole pyramid finds at that scale, and sees no face in an empty room."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

pytest.importorskip("dlib")

from snhc.tracker import face_detect  # noqa: E402
from snhc.tracker.capture import VideoSource  # noqa: E402
from snhc.tracker.face_landmarks import BOX, face_crop  # noqa: E402

CAPTURE4 = "video/headtrackr/capture4.mp4"
WALLFLOWER = "video/wallflower/MovedObject_b00000-b00900_ffv1.avi"


@pytest.fixture(scope="module")
def frames(shared_data) -> list[np.ndarray]:
    src = VideoSource(shared_data / CAPTURE4, (320, 240))
    frames = [f.image for f in src.read_batch(32)]
    src.close()
    return frames


@pytest.fixture(scope="module")
def crops(frames) -> list[np.ndarray]:
    """Upright crops of capture4's first 32 frames around where the face is on the first (he
    moves out of that place after them), cut as the tracker cuts them."""
    box = face_detect.detect_face(frames[0])
    assert box is not None
    return [face_crop(face_detect.grey(f), box.centre, 0.0, box.width).image for f in frames]


def boxes(detector, crop: np.ndarray) -> list[tuple[int, int, int, int]]:
    found, _, _ = detector.run(crop, 0, face_detect.CROP_SCORE)
    return [(r.left(), r.top(), r.right(), r.bottom()) for r in found]


def test_the_crop_detector_finds_the_whole_pyramids_boxes_at_its_scale(crops):
    one, full = face_detect._crop_detector(), face_detect._detector()
    assert one is not full  # the installed dlib's saved form was recognised and changed
    for crop in crops:
        found = boxes(one, crop)
        assert len(found) == 1  # one face, at the scale the crop is cut for
        assert found[0] in boxes(full, crop)  # the same box, without the smaller levels
        assert face_detect.face_in_crop(crop, BOX) is not None


def test_an_unknown_saved_form_keeps_the_whole_pyramid(monkeypatch):
    monkeypatch.setattr(face_detect, "_SAVED_HEAD", b"\x01\x07")
    face_detect._crop_detector.cache_clear()
    try:
        assert face_detect._crop_detector() is face_detect._detector()
    finally:
        face_detect._crop_detector.cache_clear()


@pytest.mark.slow
def test_a_face_cut_by_the_frames_edge_is_found(frames, monkeypatch):
    def cut(image: np.ndarray) -> tuple[np.ndarray, float]:  # 35% of his face past the left
        whole = face_detect.detect_face(image)
        assert whole is not None
        dx = -whole.x0 - 0.35 * whole.width
        m = np.array([[1, 0, dx], [0, 1, 0]], np.float32)
        return cv2.warpAffine(image, m, (320, 240)), whole.centre[0] + dx

    cuts = [cut(image) for image in frames[::3]]
    for image, x in cuts:
        found = face_detect.detect_face(image)
        assert found is not None and found.x0 < 0  # the box reaches past the edge
        assert abs(found.centre[0] - x) < 0.2 * found.width
    monkeypatch.setattr(face_detect, "PAD", 0.0)  # without the replicated border: mostly missed
    missed = [face_detect.detect_face(image, enlarge=False) is None for image, _ in cuts]
    assert sum(missed) > len(cuts) / 2


def test_a_small_face_is_found_in_the_enlarged_frame(frames):
    small = cv2.resize(frames[0], (160, 120), interpolation=cv2.INTER_AREA)  # a 37 px face
    assert face_detect.detect_face(small, enlarge=False) is None
    found = face_detect.detect_face(small)
    assert found is not None and 30 < found.width < 45


@pytest.mark.slow
def test_no_face_in_an_empty_room(shared_data):
    src = VideoSource(shared_data / WALLFLOWER, (320, 240))
    src.skip(300)
    room = [f.image for f in src.read_batch(10)]
    src.close()
    assert all(face_detect.detect_face(im) is None for im in room)
    g = face_detect.grey(room[0])
    for x in range(40, 300, 40):  # crops cut where a face might have been
        for side in (60.0, 100.0):
            crop = face_crop(g, (x, 120.0), 0.0, side).image
            assert face_detect.face_in_crop(crop, BOX) is None
