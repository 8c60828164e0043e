"""The face method: a head tracker for a person in view from the first frame (no empty scene).

Per frame, from five facial landmarks (tracker.face_landmarks: dlib's 5-point model):

- **roll**: the eye line's angle, clockwise on screen;
- **turn**: where the nose sits along the eye line (in eye distances): the nose is in front of
  the eyes, so turning the head moves it along the line, atan(−Δ / `TURN_DEPTH`);
- **nod**: where the nose sits below the eye line: nodding down moves it further from the
  line, asin(Δ / `NOD_DEPTH`);

each against the neutral head (the median of the first frames). The landmarks are predicted
on a crop of the face turned upright by its last roll and scaled to the detector's size, cut
where the last frame's landmarks put the face (`BOX_EYES`, `BOX_NOSE`): a tilted head, a
close-up, a small face and a face growing as the person leans in all look alike there, and
the frame's replicated border stands in for what is cut off. Every `CHECK_EVERY` frames the
detector looks in the same crop (tracker.face_detect.face_in_crop); `LOST_AFTER` looks in a
row without a face there (or landmarks that jump in size, `STEADY`) and the face is lost,
and the whole frame is searched on every frame until it is back. A face cut by the frame
(`CUT`) is not looked for, the detector needs a whole one: what is visible is measured.

**Never a silent frozen head.** A measure that cannot be trusted on a frame is held at its last
trusted value, the Observation says which and why (`*_held`, `held_reason`), and `counts`
keeps the tally per measure: a face the detector does not see ("lost"); an eye (roll) or the
nose (turn and nod) outside the frame or at its edge, or the face gone out through it ("cut by
the frame", or "face too close" when the face is larger than `TOO_CLOSE` of the frame's short
side); a roll that jumps by more than `ROLL_JUMP` from the last frame ("jump"). `status` says
it for the live player ("holding: cut by the frame").

The background method uses the same tracker for the eye line of the person's face
(tracker.pipeline): `process(frames, heads)` then searches only where the silhouette's head is.
"""

from __future__ import annotations

import math
import time
from collections import Counter, defaultdict
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from snhc.tracker.baps import head_mask, head_values
from snhc.tracker.capture import Frame
from snhc.tracker.face_detect import detect_face, face_in_crop, face_near, grey
from snhc.tracker.face_landmarks import BOX, Crop, FacePose, crop_box, face_crop, landmarks
from snhc.tracker.pipeline import Observation, TrackerConfig
from snhc.tracker.smoothing import OneEuroFilter

STAGES = ("detect", "landmarks", "bap")
SIZE = (320, 240)  # the analysis size the method is evaluated at: a long side of 320 px
CROP_EYES = 2.45  # the detector's face box in eye distances (2.3-2.7 on the shared clips):
#                   the next crop's scale, so the detector looks at a face of its own size
BOX_EYES = 2.4  # the box the landmarks are predicted from, in eye distances...
BOX_NOSE = 0.4  # ...centred this share of the way from the eyes' midpoint to the nose
LOST_AFTER = 3  # frames in a row without the face seen in its crop: the face is lost
CHECK_EVERY = 2  # the detector looks in the crop every this many frames (each one after a miss)
CUT = 0.1  # a box with more than this share outside the frame: the detector cannot see it
STEADY = 1.3  # the eye distance changing by more than this factor in a frame: not the face
ENLARGED_EVERY = 4  # while searching, every 4th frame is also searched enlarged (small faces)
SHIFTED = 0.25  # a face found further than this (in boxes) from the crop's centre: use its box
ROLL_JUMP = math.radians(20.0)  # a roll change between frames no head makes: not trusted
EDGE = 0.05  # a point nearer the frame's edge than this (eye distances) is not seen
TOO_CLOSE = 0.6  # a cut face whose box is over this share of the frame's short side
TURN_DEPTH = 0.76  # the nose in front of the eyes (eye distances): turn slope ~1 vs mp_yaw
NOD_DEPTH = 0.87  # nod = asin(Δdown / NOD_DEPTH): slope ~1 vs mp_pitch
MIRROR = True  # average the landmarks with the mirrored crop's (cancels their asymmetry)
MEASURES = ("roll", "turn", "nod")
MIN_FACE = 20  # px: a smaller face found where a head is is not measured (John's 12-15 px)
HINT_BOX = 100  # a hinted face is searched for in a crop where it would be this many pixels...
HINT_CROP = 2.2  # ...wide, the crop this many of them (the detector's pyramid: 0.5-1.6x)
HINT_EVERY = 4  # ...on every 4th frame while it is not found


class Hint(NamedTuple):
    """Where a face is expected: its centre, clockwise roll (rad) and box side (px)."""

    cx: float
    cy: float
    roll: float
    side: float


_Box = tuple[float, float, float, float]  # x0, y0, x1, y1 in a crop's pixels


@dataclass
class _Track:
    """Where the next frame's crop is cut: the predicted box's centre, the eye distance and
    the roll (all from this frame's landmarks)."""

    cx: float
    cy: float
    eyes: float
    roll: float

    @classmethod
    def of(cls, pose: FacePose) -> _Track:
        (mx, my), (nx, ny) = pose.mid, pose.nose
        return cls(mx + BOX_NOSE * (nx - mx), my + BOX_NOSE * (ny - my), pose.eyes, pose.roll)

    @property
    def side(self) -> float:
        """The predicted box's side, frame pixels."""
        return BOX_EYES * self.eyes

    def outside(self, shape: tuple[int, ...]) -> float:
        """The share of the (upright) box outside a frame of `shape` (H, W)."""
        h, w = shape[:2]
        half = self.side / 2
        x = max(0.0, min(w, self.cx + half) - max(0.0, self.cx - half))
        y = max(0.0, min(h, self.cy + half) - max(0.0, self.cy - half))
        return 1.0 - x * y / self.side ** 2


class FaceTracker:
    """Stateful face-method tracker with `Tracker`'s interface: `process(frames)` in order."""

    subject = "face"  # what it looks for (the run's summary and errors say it)
    measures = MEASURES

    def __init__(self, config: TrackerConfig | None = None, keep_masks: bool = False,
                 neutral_roll: bool = True) -> None:
        self.config = config or TrackerConfig()
        self.keep_masks = keep_masks  # attach the landmarks to Observations (debug video)
        self.neutral_roll = neutral_roll  # False: the roll is the eye line's own angle
        self.timings: dict[str, float] = defaultdict(float)
        self.frames_timed = 0
        # per measure: frames measured, and frames held by reason ("lost" frames included)
        self.counts: dict[str, Counter[str]] = {m: Counter() for m in MEASURES}
        self._filter = OneEuroFilter(self.config.min_cutoff, self.config.beta)
        self.roll_zero = 0.0
        self._status = "looking for a face"
        self.relearn()

    @property
    def status(self) -> str:
        """'looking for a face', 'face found', or 'holding: REASON' (lost, cut by the frame,
        face too close, jump) for the newest frame."""
        return self._status

    @property
    def reference_done(self) -> bool:  # the face method has no reference phase
        return True

    @property
    def reference_needed(self) -> int:
        return 0

    def relearn(self) -> None:
        """Forget the face: find it again with the detector, then take a new neutral."""
        self._track: _Track | None = None
        self._misses = 0  # frames in a row the detector did not see the face in its crop
        self._unchecked = 0  # frames since the detector last looked
        self._gone = "lost"  # how the face was lost (the held reason until it is back)
        self._searches = 0
        self._status = "looking for a face"
        self.recalibrate()

    def recalibrate(self, roll: bool = True) -> None:
        """Take the next `calibration_frames` frames with every measure trusted as the
        neutral head: turn and nod zero and, with `roll`, the roll that counts as upright."""
        self._calib: list[tuple[float, float, float]] = []
        self._calib_roll = roll and self.neutral_roll
        self._neutral: tuple[float, float] | None = None
        self._held = (0.0, 0.0, 0.0)  # last trusted roll, turn, nod (emitted when held)
        self._last_roll: float | None = None  # last frame's measured roll
        self._filter.reset()

    def process(self, frames: list[Frame],
                heads: list[Hint | None] | None = None) -> list[Observation]:
        """Analyse frames in order; one Observation per frame. `heads` (per frame, or None)
        say where a face is expected: a face not yet found is then searched there only, at
        any size from half to twice the hint's, every `HINT_EVERY`th frame (the background
        method's head, tracker.pipeline)."""
        out = [self._frame(f, heads[k], True) if heads is not None else self._frame(f)
               for k, f in enumerate(frames)]
        self.frames_timed += len(frames)
        return out

    # -- per frame ------------------------------------------------------------------------

    def _frame(self, frame: Frame, hint: Hint | None = None, hinted: bool = False) -> Observation:
        t0 = time.perf_counter()
        image = grey(frame.image)
        last, box, seen = self._track, None, True
        if last is None and hinted and hint is None:
            crop = None  # searched only where a head is
        elif last is None:
            crop, box = self._search(image, hint)
        elif not (0 <= last.cx < image.shape[1] and 0 <= last.cy < image.shape[0]):
            crop = None  # the face went out of the frame: held, as cut by it, until it is back
            self._gone = _cut_reason(last, image.shape)
        else:
            crop = face_crop(image, (last.cx, last.cy), last.roll, CROP_EYES * last.eyes)
            box = crop_box(crop, BOX * BOX_EYES / CROP_EYES)
            cut = last.outside(image.shape) > CUT  # the detector needs the whole face
            self._unchecked += 1
            if not cut and (self._misses or self._unchecked >= CHECK_EVERY):
                self._unchecked = 0
                found = face_in_crop(crop.image, BOX)
                seen = found is not None
                if found is not None and _off_centre(found[1], crop) > SHIFTED * BOX:
                    box = _box_at(found[1], box[2] - box[0])  # a fast move: where it is now
        t1 = time.perf_counter()
        self.timings["detect"] += t1 - t0
        if crop is None:
            return self._lost(frame)
        pose = FacePose.of(_points(crop, box))
        if last is not None and not 1 / STEADY <= pose.eyes / last.eyes <= STEADY:
            seen = False  # the points jumped: not the face followed so far
        self._misses = 0 if seen else self._misses + 1
        self.timings["landmarks"] += time.perf_counter() - t1
        if self._misses >= LOST_AFTER:
            self._gone = "lost"
            return self._lost(frame)
        t2 = time.perf_counter()
        self._track = track = _Track.of(pose)
        obs = self._finish(frame, pose, track, image.shape, seen)
        self.timings["bap"] += time.perf_counter() - t2
        return obs

    def _search(self, image: np.ndarray, hint: Hint | None) -> tuple[Crop | None, _Box | None]:
        """Search the whole frame, or only where `hint` says: the crop around the face found
        and its box there (None: the crop's own), or (None, None)."""
        self._searches += 1
        if hint is not None:
            if self._searches % HINT_EVERY != 1 % HINT_EVERY:
                return None, None
            crop = face_crop(image, (hint.cx, hint.cy), hint.roll, hint.side * BOX / HINT_BOX,
                             HINT_CROP)
            box = face_near(crop.image)
            if box is None or (box[2] - box[0]) / crop.scale < MIN_FACE:
                return None, None
        else:
            found = detect_face(image, enlarge=self._searches % ENLARGED_EVERY == 1)
            if found is None:
                return None, None
            crop, box = face_crop(image, found.centre, 0.0, found.width), None
        self._searches, self._misses, self._last_roll = 0, 0, None
        return crop, box

    def _lost(self, frame: Frame) -> Observation:
        """No face on this frame: nothing is emitted (the player holds the last pose); why
        (`held_reason`) is how it went: out of the frame ("cut by the frame", "face too
        close") or not seen any more ("lost")."""
        self._track = None  # search the whole frame from the next one
        obs = Observation(frame.index, frame.t, False)
        if self._status != "looking for a face":
            obs.held_reason = self._gone
            self._status = f"holding: {self._gone}"
            for m in MEASURES:
                self.counts[m][self._gone] += 1
        return obs

    def _finish(self, frame: Frame, pose: FacePose, track: _Track, shape: tuple[int, ...],
                seen: bool) -> Observation:
        """What can be trusted, calibration, holding, the filter and BAP values."""
        reason_roll, reason_face = _visible(pose, shape, track)
        if not seen:  # not seen in its crop: because it is cut by the frame, or not there
            cut = track.outside(shape) > CUT
            reason_roll = reason_face = _cut_reason(track, shape) if cut else "lost"
        roll = pose.roll
        last, self._last_roll = self._last_roll, roll
        if not reason_roll and last is not None and abs(roll - last) > ROLL_JUMP:
            reason_roll = "jump"  # a jump from the last measurement (not from the held value)
        trusted = not reason_roll and not reason_face
        if self._neutral is None and trusted:
            self._calib.append((pose.across, pose.down, roll))
            if len(self._calib) == 1 and self._calib_roll:
                self.roll_zero = roll  # until the neutral's median is known
            if len(self._calib) >= self.config.calibration_frames:
                across, down, r = np.median(np.array(self._calib), axis=0).tolist()
                self._neutral = (across, down)
                if self._calib_roll:
                    self.roll_zero = r
        obs = Observation(frame.index, frame.t, True, area=round(track.side ** 2),
                          cx=track.cx, cy=track.cy, theta=pose.roll - math.pi / 2,
                          head_cx=pose.mid[0], head_cy=pose.mid[1])
        turn, nod = 0.0, 0.0
        if self._neutral is not None:
            obs.calibrated = True
            turn = math.atan((self._neutral[0] - pose.across) / TURN_DEPTH)
            nod = _asin((pose.down - self._neutral[1]) / NOD_DEPTH)
        held = self._held
        values = (roll - self.roll_zero if not reason_roll else held[0],
                  turn if not reason_face else held[1], nod if not reason_face else held[2])
        obs.roll, obs.turn, obs.nod = values
        obs.roll_held, obs.turn_held = bool(reason_roll), bool(reason_face)
        obs.nod_held = bool(reason_face)
        obs.held_reason = reason_roll or reason_face
        for m, reason in zip(MEASURES, (reason_roll, reason_face, reason_face), strict=True):
            self.counts[m][reason or "measured"] += 1
        self._held = values
        self._status = f"holding: {obs.held_reason}" if obs.held_reason else "face found"
        mirrored = self.config.mirrored
        obs.raw = head_values(values[0], values[1], mirrored, nod_down=values[2])
        f_roll, f_turn, f_nod = self._filter(frame.t, list(values))
        obs.values = head_values(float(f_roll), float(f_turn), mirrored, nod_down=float(f_nod))
        obs.mask = head_mask(nod=True)
        if self.keep_masks:
            obs.points = np.array([pose.left_eye, pose.right_eye, pose.nose])
        return obs

    def stage_ms(self) -> dict[str, float]:
        """Mean milliseconds per frame and stage."""
        n = max(self.frames_timed, 1)
        return {s: 1e3 * self.timings[s] / n for s in STAGES if s in self.timings}


def _points(crop: Crop, box: tuple[float, float, float, float] | None) -> np.ndarray:
    """The five landmarks in frame pixels, with `MIRROR` the mean of the crop's and its
    mirror image's (the model's left-right bias cancels; the noise falls by about √2)."""
    points = landmarks(crop, box)
    if not MIRROR:
        return points
    return (points + landmarks(crop, box, mirror=True)) / 2


def _off_centre(xy: tuple[float, float], crop: Crop) -> float:
    c = crop.image.shape[0] / 2
    return math.hypot(xy[0] - c, xy[1] - c)


def _box_at(xy: tuple[float, float], side: float) -> tuple[float, float, float, float]:
    return xy[0] - side / 2, xy[1] - side / 2, xy[0] + side / 2, xy[1] + side / 2


def _visible(pose: FacePose, shape: tuple[int, ...], track: _Track) -> tuple[str, str]:
    """Why roll, and why turn and nod, cannot be trusted from what the frame shows ("" when
    they can): the eyes' corners (roll), and the nose too (turn, nod), clear of the frame's
    edge (beyond it, the model places them on the replicated border)."""
    h, w = shape[:2]
    margin = EDGE * pose.eyes
    x, y = pose.points[:, 0], pose.points[:, 1]
    inside = (x >= margin) & (x <= w - 1 - margin) & (y >= margin) & (y <= h - 1 - margin)
    eyes = bool(inside[:4].all())
    if eyes and inside[4]:
        return "", ""
    reason = _cut_reason(track, shape)
    return ("" if eyes else reason), reason


def _cut_reason(track: _Track, shape: tuple[int, ...]) -> str:
    """A face cut by the frame's edge: too close when its box is over `TOO_CLOSE` of the
    frame's short side, else only cut (off to one side)."""
    close = track.side > TOO_CLOSE * min(shape[:2])
    return "face too close" if close else "cut by the frame"


def _asin(x: float) -> float:
    return math.asin(max(-1.0, min(1.0, x)))

