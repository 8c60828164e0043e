"""The tracker on real footage: Wallflower MovedObject and the composites with exact truth."""

import csv
import math

import cv2
import numpy as np
import pytest

from snhc.tracker.capture import VideoSource
from snhc.tracker.pipeline import Tracker, TrackerConfig

PERSON_ENTERS = 637  # the dataset script: "00637 - John enters scene"


def _track(path, start: int, stop: int, **config):
    src = VideoSource(path)
    src.peek(1)
    config.setdefault("size", src.frame_size)
    src.skip(start)
    tracker = Tracker(TrackerConfig(**config), keep_masks=True)
    out = []
    while src.index < stop and (frames := src.read_batch(min(32, stop - src.index))):
        out += tracker.process(frames)
    return out


@pytest.mark.slow
def test_wallflower_person_appears_at_637_and_the_head_is_tracked(wallflower):
    # reference 400-549 (empty room), so frames 550-636 test for false alarms on real noise
    obs = _track(wallflower, 400, 800)
    assert obs[0].frame == 550
    assert not [o.frame for o in obs if o.found and o.frame < PERSON_ENTERS]
    first = next(o.frame for o in obs if o.found)
    assert PERSON_ENTERS <= first <= 641
    seated = [o for o in obs if 700 <= o.frame < 800]
    assert all(o.found for o in seated)
    # John sits at the table: his silhouette's centroid barely moves...
    cx = np.array([o.cx for o in seated])
    cy = np.array([o.cy for o in seated])
    assert cx.std() < 3 and cy.std() < 3
    # ...and the head centroid is on his silhouette, above the body centroid, nearly upright
    off = [cv2.distanceTransform((~o.person).astype(np.uint8), cv2.DIST_L2, 3)[
        round(o.head_cy), round(o.head_cx)] for o in seated]
    # px from the nearest pixel of his silhouette. His reflection on the table joins his
    # region; without the head window (tracker.head.HEAD_WINDOW) 13 of these 100 frames
    # latched onto it (docs/tracker.md)
    assert np.mean(np.array(off) <= 2.0) > 0.95
    assert np.median([o.cy - o.head_cy for o in seated]) > 20
    assert np.median(np.abs(np.degrees([o.roll for o in seated]))) < 10
    # his face is 12-15 px wide: too small for the eye line, so the silhouette gives the roll
    assert not any(o.points is not None for o in obs)


def _composite_run(folder):
    obs = _track(folder / "composite.avi", 0, 637)
    with open(folder / "gt.csv") as fh:
        gt = {int(r["frame"]): r for r in csv.DictReader(fh)}
    masks = np.load(folder / "masks.npz")["masks"]
    return obs, gt, masks


@pytest.fixture(scope="module")
def composite_run(composite):
    return _composite_run(composite)


def _roll_errors(obs, gt) -> np.ndarray:
    return np.array([math.degrees(o.roll) - float(gt[o.frame]["gt_roll_deg"]) for o in obs])


@pytest.mark.slow
def test_composite_mask_and_roll_against_exact_truth(composite_run):
    obs, gt, masks = composite_run
    assert all(gt[o.frame]["person"] == "1" for o in obs)  # tracking starts after the reference
    assert all(o.found for o in obs)
    iou = [(o.person & masks[o.frame]).sum() / (o.person | masks[o.frame]).sum() for o in obs]
    assert np.mean(iou) > 0.95
    err = _roll_errors(obs, gt)
    assert np.abs(err).mean() < 1.0  # 0.62° (the silhouette alone: 1.44°)
    assert np.percentile(np.abs(err), 95) < 2.0
    assert np.mean([o.points is not None for o in obs]) > 0.95  # the eye line gave the roll
    ys, xs = np.mgrid[0:120, 0:160]
    for o in obs[::10]:
        m = masks[o.frame]
        assert math.hypot(o.cx - xs[m].mean(), o.cy - ys[m].mean()) < 1.0  # Eq. 5 centroid
        assert m[round(o.head_cy), round(o.head_cx)]


@pytest.mark.slow
def test_another_composite_larger_rolls_later_in_the_talk(shared_data, tmp_path):
    """make_composite.py with rolls of ±35° (the head at up to 57°) on franck's frames from
    a later part of his talk (5 fps: his frames 0-2330), where the silhouette alone gave
    3.6-6.0° (its head band breaks past 40°)."""
    import subprocess
    import sys

    tool = shared_data.parent / "tools" / "make_composite.py"
    if not tool.is_file():
        pytest.skip(f"{tool} not found")
    subprocess.run([sys.executable, str(tool), str(shared_data / "video"), str(tmp_path),
                    "--fps", "5", "--roll-amp", "35"], check=True, capture_output=True,
                   timeout=300)
    obs, gt, _ = _composite_run(tmp_path)
    assert all(o.found for o in obs)
    err = _roll_errors(obs, gt)
    assert np.abs(err).mean() < 1.0 and np.percentile(np.abs(err), 95) < 2.5


@pytest.mark.slow
def test_composite_turn_follows_the_reference_yaw(composite_run):
    obs, gt, _ = composite_run
    pairs = [(math.degrees(o.turn), float(gt[o.frame]["gt_yaw_ref_deg"]))
             for o in obs if o.calibrated]
    turn, yaw = np.array(pairs).T
    assert np.corrcoef(turn, yaw)[0, 1] > 0.9  # the face's turn (the silhouette's: 0.78)
