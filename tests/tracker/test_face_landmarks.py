"""The landmarks: dlib's 5-point model found without importing its package, its points on a
real face in an upright crop, the mirrored prediction, and the face frame's conventions."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("dlib")

from snhc.tracker.capture import VideoSource  # noqa: E402
from snhc.tracker.face_detect import detect_face, grey  # noqa: E402
from snhc.tracker.face_landmarks import FacePose, face_crop, landmarks, model_path  # noqa: E402

CAPTURE4 = "video/headtrackr/capture4.mp4"


@pytest.fixture(scope="module")
def frame(shared_data) -> np.ndarray:
    src = VideoSource(shared_data / CAPTURE4, (320, 240))
    image = src.read().image
    src.close()
    return image


def test_the_model_is_found_without_importing_its_package():
    import sys

    path = model_path()
    assert path.name == "shape_predictor_5_face_landmarks.dat" and path.stat().st_size > 5e6
    assert "face_recognition_models" not in sys.modules  # its __init__ needs pkg_resources


def test_the_five_points_sit_on_the_eyes_and_the_nose(frame):
    box = detect_face(frame)
    assert box is not None
    crop = face_crop(grey(frame), box.centre, 0.0, box.width)
    pose = FacePose.of(landmarks(crop))
    # capture4's first frame: he looks at the camera, upright; the eyes 31 px apart at 320x240
    assert 26 < pose.eyes < 36
    assert pose.left_eye[0] < pose.nose[0] < pose.right_eye[0]
    assert abs(math.degrees(pose.roll)) < 4
    assert abs(pose.across) < 0.1 and 0.45 < pose.down < 0.75


def test_a_tilted_face_in_a_crop_turned_upright_gives_the_tilt(frame):
    import cv2

    box = detect_face(frame)
    assert box is not None
    upright = FacePose.of(landmarks(face_crop(grey(frame), box.centre, 0.0, box.width)))
    for degrees in (-30.0, -12.0, 12.0, 30.0):  # clockwise on screen
        m = cv2.getRotationMatrix2D(box.centre, -degrees, 1.0)
        tilted = cv2.warpAffine(grey(frame), m, (320, 240), borderMode=cv2.BORDER_REFLECT)
        # the crop is turned by the roll the tracker expects (here the true one)
        crop = face_crop(tilted, box.centre, math.radians(degrees), box.width)
        pose = FacePose.of(landmarks(crop))
        assert math.degrees(pose.roll - upright.roll) == pytest.approx(degrees, abs=1.0)
        assert pose.down == pytest.approx(upright.down, abs=0.05)  # in the face's own frame


def test_the_mirrored_prediction_finds_the_same_points(frame):
    box = detect_face(frame)
    assert box is not None
    crop = face_crop(grey(frame), box.centre, 0.0, box.width)
    plain, mirror = landmarks(crop), landmarks(crop, mirror=True)
    assert np.abs(plain - mirror).max() < 2.0  # px, each point with its own label
    assert not np.array_equal(plain, mirror)  # a second, different prediction


def test_the_face_frame_conventions():
    # dlib's order: the image-right eye's outer and inner corner, the image-left eye's, the nose
    eyes = np.array([[70.0, 50.0], [60.0, 50.0], [30.0, 50.0], [40.0, 50.0]])
    pose = FacePose.of(np.vstack([eyes, [50.0, 74.0]]))
    assert pose.left_eye == (35.0, 50.0) and pose.right_eye == (65.0, 50.0)
    assert pose.eyes == 30.0 and pose.roll == 0.0
    assert pose.across == 0.0 and pose.down == pytest.approx(0.8)
    turned = FacePose.of(np.vstack([eyes, [44.0, 74.0]]))  # nose towards image-left
    assert turned.across == pytest.approx(-0.2)
    c, s = math.cos(0.2), math.sin(0.2)  # the whole face turned clockwise on screen
    rot = np.array([[c, -s], [s, c]])
    tilted = FacePose.of((np.vstack([eyes, [50.0, 74.0]]) - 50) @ rot.T + 50)
    assert tilted.roll == pytest.approx(0.2) and tilted.down == pytest.approx(0.8)
