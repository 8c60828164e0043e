"""The face method on real footage: every shared desk clip against its reference angles, the
same clips in other frame shapes, leaning in and leaving the frame; a real face rotated by known
angles, a person who leaves (Wallflower's empty room stands in) and comes back."""

from __future__ import annotations

import csv
import math
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("dlib")

from snhc.tools import clip_variants as variants  # noqa: E402
from snhc.tools.eval_tracker import CLIPS, face_figures, track  # noqa: E402
from snhc.tracker.baps import TILT, head_values  # noqa: E402
from snhc.tracker.capture import Frame, VideoSource  # noqa: E402
from snhc.tracker.face import FaceTracker  # noqa: E402
from snhc.tracker.pipeline import TrackerConfig  # noqa: E402

CAPTURE4 = "video/headtrackr/capture4.mp4"
WALLFLOWER = "video/wallflower/MovedObject_b00000-b00900_ffv1.avi"
SIZE = (320, 240)

# Per clip: the frames tracked (None: the whole clip) and the least each figure must reach
# there: measured share, roll MAE (at most, degrees), roll r, turn r, nod r. The whole clips'
# figures are in docs/tracker.md; these leave a margin of about 0.1 in r and 0.25° in MAE.
CLIP_FIGURES = {
    "capture4": (None, 0.95, 0.80, 0.95, 0.90, 0.75),
    "cap12_edit": (None, 0.95, 0.75, 0.85, 0.90, 0.75),
    "franck": (1600, 0.95, 0.75, 0.95, 0.85, 0.45),
    "liveportrait_d3": (None, 0.95, 0.85, 0.90, 0.80, 0.70),
    "liveportrait_d6": (None, 0.95, 1.20, 0.85, 0.60, 0.40),
    "openface_default": (None, 0.95, 0.75, 0.90, 0.85, 0.75),
}
WHOLE_FRANCK = (0.95, 0.75, 0.95, 0.90, 0.45)  # all 4800 frames (the slow test)


def read(path, n: int, start: int = 0) -> list[Frame]:
    src = VideoSource(path, SIZE)
    src.skip(start)
    frames = src.read_batch(n)
    src.close()
    return frames


def run(tracker: FaceTracker, frames: list[Frame], batch: int = 16) -> list:
    out = []
    for i in range(0, len(frames), batch):
        out += tracker.process(frames[i : i + batch])
    return out


def check(figures, measured: float, mae: float, roll_r: float, turn_r: float, nod_r: float):
    assert figures.measured >= measured, figures
    assert figures.roll_mae <= mae, figures
    assert figures.roll_r >= roll_r and figures.turn_r >= turn_r and figures.nod_r >= nod_r, (
        figures)  # the right sign: turn and nod correlate positively with the reference


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CLIP_FIGURES))
def test_each_desk_clip_follows_its_reference(shared_data, name):
    stop, *least = CLIP_FIGURES[name]
    obs = track(shared_data / CLIPS[name], stop=stop, face=True)
    check(face_figures(shared_data, name, CLIPS[name], obs=obs), *least)


@pytest.mark.slow
def test_the_whole_of_franck_follows_its_reference(shared_data):
    check(face_figures(shared_data, "franck", CLIPS["franck"]), *WHOLE_FRANCK)


@pytest.fixture(scope="module")
def capture4(shared_data) -> list[Frame]:
    return read(shared_data / CAPTURE4, 150)


def rotated(image: np.ndarray, centre: tuple[float, float], degrees_cw: float) -> np.ndarray:
    import cv2

    m = cv2.getRotationMatrix2D(centre, -degrees_cw, 1.0)  # OpenCV: positive = anticlockwise
    return cv2.warpAffine(image, m, SIZE, flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)


@pytest.mark.slow
def test_roll_follows_a_real_face_rotated_by_known_angles(capture4):
    image = capture4[0].image
    angles = [0.0] * 12 + [a for k in range(1, 9) for a in [5.0 * k] * 3]
    angles += [a for k in range(7, -9, -1) for a in [5.0 * k] * 3]  # to 40° and to -40°
    frames = [Frame(i, i / 20, rotated(image, (177, 153), a)) for i, a in enumerate(angles)]
    obs = run(FaceTracker(TrackerConfig(size=SIZE)), frames)
    assert all(o.found and o.calibrated and not o.roll_held for o in obs[12:])
    for o, angle in zip(obs, angles, strict=True):
        if o.frame >= 12 and angles[o.frame - 1] == angle:  # settled on this angle
            assert math.degrees(o.roll) == pytest.approx(angle, abs=1.0), o.frame
            assert abs(math.degrees(o.turn)) < 3 and abs(math.degrees(o.nod)) < 3  # no leak


def test_a_roll_jump_is_held_then_trusted_again(capture4):
    image = capture4[0].image
    frames = [Frame(i, i / 20, image if i < 12 else rotated(image, (177, 153), 30.0))
              for i in range(24)]
    tracker = FaceTracker(TrackerConfig(size=SIZE))
    obs = run(tracker, frames)
    assert obs[12].roll_held and obs[12].roll == obs[11].roll  # 30° in one frame: held
    assert obs[12].held_reason == "jump" and tracker.counts["roll"]["jump"] >= 1
    assert not any(o.roll_held for o in obs[14:])  # the measure settled: trusted again
    assert math.degrees(obs[-1].roll) == pytest.approx(30.0, abs=1.0)


@pytest.mark.slow
def test_face_found_again_after_the_person_leaves(capture4, shared_data):
    empty = read(shared_data / WALLFLOWER, 20, start=300)  # the empty conference room
    frames = capture4[:40] + empty + capture4[40:80]
    frames = [replace(f, index=i, t=i / 20) for i, f in enumerate(frames)]
    tracker = FaceTracker(TrackerConfig(size=SIZE))
    obs = run(tracker, frames)
    found = [o.found for o in obs]
    assert all(found[:40]) and not any(found[44:60])  # lost within four frames of leaving
    assert all(o.held_reason == "lost" for o in obs[40:60])  # held meanwhile, and said why
    assert all(found[61:])  # and found again on his return
    assert tracker.status == "face found"
    assert tracker.counts["roll"]["lost"] == 20 and tracker.counts["roll"]["measured"] == 80
    # (the frames before he is declared lost are held as lost: none is measured on the room)


@pytest.mark.slow
def test_nothing_found_on_an_empty_scene(shared_data):
    tracker = FaceTracker(TrackerConfig(size=SIZE))
    obs = run(tracker, read(shared_data / WALLFLOWER, 10, start=300))
    assert not any(o.found for o in obs) and tracker.status == "looking for a face"
    assert not any(o.held_reason for o in obs)  # nothing was held: no face was ever seen


@pytest.fixture(scope="module")
def variant(shared_data, tmp_path_factory):
    """`variant(name, label, transform, frames)` -> the clip changed (written once)."""
    folder, made = tmp_path_factory.mktemp("variants"), {}

    def make(name: str, label: str, transform, frames: int | None = None):
        if label not in made:
            made[label] = variants.write_variant(shared_data / CLIPS[name],
                                                 folder / f"{label}.avi", transform, frames)
        return made[label]

    return make


@pytest.mark.slow
@pytest.mark.parametrize("shape", list(variants.SHAPES))
def test_any_frame_shape_keeps_its_aspect_ratio_and_is_measured(shared_data, variant, shape):
    # openface_default (640x480) cropped and scaled to a phone's portrait, a square, HD
    name = "openface_default"
    centre = variants.face_centre(shared_data / f"video/reference/{name}.ref.csv")
    size = variants.SHAPES[shape]
    clip = variant(name, shape.split()[0], variants.reshaped(size, centre), 90)
    src = VideoSource(clip, SIZE)
    src.peek(1)
    w, h = src.frame_size
    assert max(w, h) == 320 and abs(w / h - size[0] / size[1]) < 0.01  # the long side bound
    src.close()
    figures = face_figures(shared_data, name, "", obs=track(clip, face=True))
    assert figures.measured >= 0.95 and figures.roll_mae < 1.0 and figures.roll_r > 0.9


@pytest.mark.slow
def test_leaning_in_keeps_the_visible_face_measured(shared_data, variant):
    # openface_default: the picture zoomed 1-2.5x about his face and back every 3 s (up to
    # 8% a frame at 15 fps): his face grows past the frame's edges
    name = "openface_default"
    centre = variants.face_centre(shared_data / f"video/reference/{name}.ref.csv")
    clip = variant(name, "lean", variants.lean(centre))
    obs = track(clip, face=True)
    figures = face_figures(shared_data, name, "", obs=obs)
    assert figures.measured >= 0.9 and figures.lost == 0  # measured from what is visible
    assert set(figures.reasons) <= {"face too close"}  # where an eye left the frame
    assert figures.roll_mae < 0.8 and figures.roll_r > 0.9
    biggest = max(o.area for o in obs if o.found) ** 0.5  # the face box's side, px
    assert biggest > 0.6 * 240  # the face grew past most of the frame's height


@pytest.mark.slow
def test_a_face_leaving_the_frame_is_held_as_cut_by_it(shared_data, variant):
    import cv2

    name = "openface_default"
    centre = variants.face_centre(shared_data / f"video/reference/{name}.ref.csv")
    first = cv2.VideoCapture(str(shared_data / CLIPS[name])).read()[1]
    from snhc.tracker.face_detect import detect_face

    box = detect_face(first)
    assert box is not None
    clip = variant(name, "leave", variants.leave(centre, box.width), 180)
    tracker = FaceTracker(TrackerConfig(size=SIZE))
    src = VideoSource(clip, SIZE)
    obs = run(tracker, src.read_batch(180))
    reasons = {o.held_reason for o in obs}
    assert reasons <= {"", "cut by the frame", "face too close"}  # never "lost"
    assert "cut by the frame" in reasons
    # while both eyes are in view the roll is measured, then held at its last value
    eyes_in = [o for o in obs if o.found and not o.roll_held]
    assert len(eyes_in) > 90
    last = None
    for o in (o for o in obs if o.found):
        if o.roll_held:
            assert o.roll == last  # the last trusted value, not a guess
        last = o.roll
    assert all(o.found for o in obs[-20:])  # back in the frame: found again


def test_the_table_says_which_measures_were_held_and_why(capture4, tmp_path):
    import cv2

    from snhc.tracker.table import MeasurementTable

    image = capture4[0].image

    def moved(i: int) -> np.ndarray:  # from frame 15 on he slides out of the frame, right
        dx = 12.0 * max(0, i - 14)
        return cv2.warpAffine(image, np.float32([[1, 0, dx], [0, 1, 0]]), SIZE)

    table = MeasurementTable(tmp_path / "t.csv")
    for o in run(FaceTracker(TrackerConfig(size=SIZE)), [Frame(i, i / 20, moved(i))
                                                         for i in range(30)]):
        table.write(o)
    table.close()
    with open(tmp_path / "t.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["roll_held"] for r in rows[12:15]] == ["0"] * 3 and rows[14]["nod_deg"] != ""
    assert all(r["held_reason"] == "" for r in rows[:15])
    held = [r for r in rows if r["held_reason"]]
    cut = [r for r in held if r["found"] == "1"]
    assert cut and all(r["held_reason"] == "cut by the frame" and r["roll_held"] == "1"
                       for r in cut)
    gone = [r for r in held if r["found"] == "0"]  # out of the frame: nothing written
    assert gone and all(r["held_reason"] == "cut by the frame" for r in gone)
    assert rows[-1]["found"] == "0"


def test_nod_bap_sign():
    values = head_values(0.0, 0.0, nod_down=0.1)
    assert values[TILT - 1] == -10000  # a nod down is a negative skullbase_tilt
    assert head_values(0.0, 0.0, mirrored=True, nod_down=0.1)[TILT - 1] == -10000
