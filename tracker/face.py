"""The face method: a head tracker for a person in view from the first frame (no empty scene).

Per face: find it with a detector (tracker.face_detect), learn its colour (a YCrCb ratio
histogram, tracker.face_colour), then per frame back-project the colour into a face
probability map, follow the face with an elliptical search window that moves and turns with
it (CAMShift-style mean shift), and take **image moments** in the window (tracker.face_window):

- roll: the mean of two orientations (Eq. 6): the probability map's (the face's outline) and
  the eye band's dark pixels' (the eye line), clockwise on screen;
- turn and nod: where the detector, run on an upright crop around the window, puts the face
  (its eyes, nose and mouth) against the map's centroid, in face widths in the head's upright
  frame, minus the same at the neutral: the features turn and nod with the nose, the skin's
  outline much less (`TURN_FULL`, `NOD_FULL`); a talking jaw moves the centroid too, so the
  nod adds two measures it does not move: the eyes' drop in the upper half of the map
  (`EYE_DROP`) and the mouth's rise towards the box's centre (`MOUTH_RISE`).

Per pixel everything is batched torch: the colour lookup and every window pass run on a
chunk of frames at once, all starting from the last frame's window, with a first, broad
pass that catches a head that moved. The whole frame is searched again every
`REDETECT_EVERY` frames (the face's size; a window that drifted off it), and on every frame
once the face is lost (the window's face density fell under `LOST_DENSITY` of the learnt one):
the person left, and is found again when they come back. A measure that cannot be trusted on
a frame (the window cut by the frame's edge, a hand over the face, a roll jump, no face in
the crop) is held at its last trusted value, and the Observation says so (`*_held`).
"""

from __future__ import annotations

import math
import time
from collections import defaultdict

import cv2
import numpy as np
import torch

from snhc.tracker.baps import head_mask, head_values
from snhc.tracker.capture import Frame
from snhc.tracker.face_colour import ColourModel, colour_index
from snhc.tracker.face_detect import Box, detect_face, locate_face
from snhc.tracker.face_window import Window, WindowGeometry, window_area, window_tensor
from snhc.tracker.pipeline import Observation, TrackerConfig
from snhc.tracker.smoothing import OneEuroFilter

STAGES = ("colour", "window", "detect", "bap")
SIZE = (320, 240)  # the analysis size the method is evaluated at (160x120: a 36 px face)
BROAD = 1.6  # the first pass's window, times the normal one (a head that moved)
ITERATIONS = 3  # mean-shift passes after the broad one
SETTLED = (0.2, 0.003)  # px, rad: a pass that moves every window less ends the passes
LOST_DENSITY = 0.35  # face probability per window pixel, times the learnt one: below, lost
CROWDED = 1.6  # above this times the learnt density a hand or a neck is in the window
ROLL_JUMP = math.radians(20.0)  # a roll change between frames no head makes: not trusted
EYE_AGREES = math.radians(20.0)  # an eye line further than this from the outline is not one
REDETECT_EVERY = 50  # frames between whole-frame detections while the face is tracked
TRACK_CHUNK = 8  # frames whose windows are followed at once (more: temporaries leave the cache)
CELL_SHIFTS = ((0.0, 0.0), (4.0, 4.0))  # crop offsets (crop pixels) of the detector's runs
TURN_FULL = 0.5  # feature shift (face widths) of a 90° turn: slope 0.8-1.1 against mp_yaw
# the nod cue's weights: nod r (capture4 / cap12 / franck) 0.74 / 0.72 / 0.40 from the box alone,
# 0.76 / 0.68 / 0.57 with twice the eyes' drop, 0.79 / 0.77 / 0.68 with these (0.78 / 0.74 /
# 0.72 with the one-level crop detector, tracker.face_detect)
EYE_DROP = 1.5  # the eyes' drop (face widths)
MOUTH_RISE = 1.0  # the mouth's place under the box's centre (face widths; it rises nodding down)
NOD_FULL = 0.7  # nod cue (face widths) of a 90° nod: slope 0.8-1.2 against mp_pitch


class FaceTracker:
    """Stateful face-method tracker with `Tracker`'s interface: `process(frames)` in order."""

    def __init__(self, config: TrackerConfig | None = None, keep_masks: bool = False) -> None:
        self.config = config or TrackerConfig()
        self.keep_masks = keep_masks  # attach the probability map and window to Observations
        self.geometry = WindowGeometry(self.config.size)
        w, h = self.config.size
        self.half_geometry = WindowGeometry((-(-w // 2), -(-h // 2)))  # every second pixel
        self.timings: dict[str, float] = defaultdict(float)
        self.frames_timed = 0
        self._filter = OneEuroFilter(self.config.min_cutoff, self.config.beta)
        self.roll_zero = 0.0
        self.relearn()

    @property
    def status(self) -> str:
        return "face found" if self._window is not None else "looking for a face"

    @property
    def reference_done(self) -> bool:  # the face method has no reference phase
        return True

    @property
    def reference_needed(self) -> int:
        return 0

    def relearn(self) -> None:
        """Forget the face: find it again with the detector and learn its colour anew."""
        self._model: ColourModel | None = None
        self._window: Window | None = None
        self._density = 0.0  # learnt face probability per window pixel
        self._since_detect = 0
        self.recalibrate()

    def recalibrate(self, roll: bool = True) -> None:
        """Take the next `calibration_frames` frames with the face located as the neutral
        head: turn and nod zero and, with `roll`, the roll that counts as upright."""
        self._calib: list[tuple[float, float, float]] = []
        self._calib_roll = roll
        self._neutral: tuple[float, float] | None = None
        self._held = (0.0, 0.0, 0.0)  # last trusted roll, turn, nod
        self._last_roll: float | None = None  # last frame's measured roll
        self._last_cue: tuple[int, tuple[float, float]] | None = None  # frame index, cue
        self._filter.reset()

    # -- per batch ------------------------------------------------------------------------

    @torch.inference_mode()
    def process(self, frames: list[Frame]) -> list[Observation]:
        """Analyse frames in order; one Observation per frame."""
        out: list[Observation] = []
        if not frames:
            return out
        t0 = time.perf_counter()
        images = torch.from_numpy(np.stack([f.image for f in frames]))
        colours = colour_index(images)
        self.timings["colour"] += time.perf_counter() - t0
        i = 0
        while i < len(frames):
            if self._window is None or self._since_detect >= REDETECT_EVERY:
                self._detect(frames[i], images[i])
                if self._window is None:
                    out.append(Observation(frames[i].index, frames[i].t, False))
                    i += 1
                    continue
            # track until the next whole-frame detection, the end of the batch or of a chunk
            j = min(len(frames), i + TRACK_CHUNK, i + max(1, REDETECT_EVERY - self._since_detect))
            done = self._track(frames[i:j], images[i:j], colours[i:j])
            out += done
            i += len(done)
        self.frames_timed += len(frames)
        return out

    def _detect(self, frame: Frame, image: torch.Tensor) -> None:
        """Search the whole frame; (re)start the window there, learning the colour if new."""
        t0 = time.perf_counter()
        box = detect_face(frame.image)
        self._since_detect = 0
        if box is not None:
            if self._model is None:
                w, h = self.config.size
                x0, y0 = max(0, int(box.x0)), max(0, int(box.y0))
                x1, y1 = min(w, math.ceil(box.x1)), min(h, math.ceil(box.y1))
                self._model = ColourModel.learn(image, (x0, y0, x1, y1))
            self._window = _adopt(box, self._window)
        self.timings["detect"] += time.perf_counter() - t0

    def _track(self, frames: list[Frame], images: torch.Tensor,
               colours: torch.Tensor) -> list[Observation]:
        """Follow the window through `frames` (all starting from the last window); stops after
        the first frame on which the face is lost (the caller searches the frame again)."""
        assert self._model is not None and self._window is not None
        t0 = time.perf_counter()
        geo, prob = self.geometry, self._model.probability(colours)
        # the windows as Python lists: each pass reads its moments back once and does the
        # per-window arithmetic in floats (a torch op per scalar cost more than the pass)
        start = self._window
        wins = [[start.cx, start.cy, start.roll, start.width] for _ in frames]
        # the broad pass only places the windows: every second pixel of the map is enough
        half = [[cx / 2, cy / 2, r, w / 2] for cx, cy, r, w in wins]
        found = self.half_geometry.window_moments(prob[:, ::2, ::2], half, BROAD)
        for w, (cx, cy, _, _) in zip(wins, found, strict=True):
            w[0], w[1] = _kept(2 * cx, w[0]), _kept(2 * cy, w[1])
        for _ in range(ITERATIONS):
            found, moved = geo.window_moments(prob, wins, 1.0), [0.0, 0.0]
            for w, (cx, cy, roll, _) in zip(wins, found, strict=True):
                new = _kept(cx, w[0]), _kept(cy, w[1]), _kept(roll, w[2])
                moved[0] = max(moved[0], abs(new[0] - w[0]), abs(new[1] - w[1]))
                moved[1] = max(moved[1], abs(new[2] - w[2]))
                w[:3] = new
            if moved[0] <= SETTLED[0] and moved[1] <= SETTLED[1]:
                break  # a fixed point: more passes give the same windows
        mass = [f[3] for f in found]
        win = window_tensor([Window(*w) for w in wins])
        eye, drop = geo.eye_band(images, prob, win)
        rolls = [_eye_roll(w[2], e) for w, e in zip(wins, eye.tolist(), strict=True)]
        drops = drop.tolist()
        density = [m / window_area(self._window.width) for m in mass]
        if self._density == 0.0:  # the first frame of a new face: its density is the norm
            self._density = max(density[0], 1e-6)
        edge = geo.on_edge(win).tolist()
        t1, detect0 = time.perf_counter(), self.timings["detect"]
        out = []
        for k, frame in enumerate(frames):
            cx, cy, roll, width = win[k].tolist()
            ratio = density[k] / self._density
            if ratio < LOST_DENSITY:
                out.append(Observation(frame.index, frame.t, False, area=int(mass[k])))
                self._window = None  # lost: search the whole frame from the next one
                break
            self._window = Window(cx, cy, roll, width)
            trusted = not edge[k] and ratio <= CROWDED
            obs = self._finish(frame, self._window, rolls[k], drops[k], trusted)
            obs.area, obs.ratio = int(mass[k]), ratio
            if self.keep_masks:
                obs.fg = (prob[k] >= 0.5).numpy()
                obs.person = geo.inside(win[k : k + 1], 1.0)[0].numpy()
            out.append(obs)
        self._since_detect += len(out)
        self.timings["window"] += t1 - t0
        self.timings["bap"] += time.perf_counter() - t1 - (self.timings["detect"] - detect0)
        return out

    # -- per frame ------------------------------------------------------------------------

    def _finish(self, frame: Frame, win: Window, roll: float, drop: float,
                trusted: bool) -> Observation:
        """Calibration, the measures, holding, the filter and BAP values for one frame."""
        obs = Observation(frame.index, frame.t, True, cx=win.cx, cy=win.cy,
                          theta=win.roll - math.pi / 2, head_cx=win.cx, head_cy=win.cy)
        t0 = time.perf_counter()
        cues = self._cues(frame, win)
        self.timings["detect"] += time.perf_counter() - t0
        if cues is not None and math.isfinite(drop):  # the nod's second cue: the eyes' drop
            cues = (cues[0], cues[1] + EYE_DROP * drop)
        elif cues is not None:
            cues = None
        if self._neutral is None and cues is not None:
            self._calib.append((*cues, roll))
            if len(self._calib) >= self.config.calibration_frames:
                du, dv, r = np.median(np.array(self._calib), axis=0).tolist()
                self._neutral = (du, dv)
                if self._calib_roll:
                    self.roll_zero = r
        obs.roll = roll - self.roll_zero
        turn, nod = self._held[1], self._held[2]
        if self._neutral is not None:
            obs.calibrated = True
            if cues is not None:
                du, dv = cues[0] - self._neutral[0], cues[1] - self._neutral[1]
                turn, nod = _asin(-du / TURN_FULL), _asin(dv / NOD_FULL)
        # a jump from the last frame's measurement (not from the held value: a measure that
        # settles again is trusted again)
        last, self._last_roll = self._last_roll, roll
        roll_ok = trusted and (last is None or abs(roll - last) <= ROLL_JUMP)
        face_ok = trusted and cues is not None
        roll = obs.roll if roll_ok else self._held[0]
        turn, nod = (turn, nod) if face_ok else self._held[1:]
        obs.roll_held, obs.turn_held, obs.nod_held = not roll_ok, not face_ok, not face_ok
        obs.roll, obs.turn, obs.nod = roll, turn, nod  # a held measure: its last trusted value
        self._held = (roll, turn, nod)
        mirrored = self.config.mirrored
        obs.raw = head_values(roll, turn, mirrored, nod_down=nod)
        f_roll, f_turn, f_nod = self._filter(frame.t, [roll, turn, nod])
        obs.values = head_values(float(f_roll), float(f_turn), mirrored, nod_down=float(f_nod))
        obs.mask = head_mask(nod=True)
        return obs

    def _cues(self, frame: Frame, win: Window) -> tuple[float, float] | None:
        """Where the detector puts the face against the window's centroid, in face widths in
        the head's upright frame (u to the face's image-right, v down), v less the mouth's
        place under the box; None if not found.

        The detector's boxes sit on its 8-pixel HOG cells: alone, the box moves in steps of
        a tenth of the face (about 11° of turn). So successive frames search crops half a
        cell apart (`CELL_SHIFTS`, in turn) and the cue is the mean of this frame's and the
        previous frame's (turn r 0.61 -> 0.83 on cap12 for both crops on every frame; in
        turn it costs one detector run per frame, not two)."""
        grey = cv2.cvtColor(frame.image, cv2.COLOR_BGR2GRAY)
        shift = CELL_SHIFTS[frame.index % len(CELL_SHIFTS)]
        found = locate_face(grey, win.cx, win.cy, win.roll, win.width, shift)
        last, self._last_cue = self._last_cue, None
        if found is None or not math.isfinite(found.mouth):
            return None
        dx, dy = (found.x - win.cx) / win.width, (found.y - win.cy) / win.width
        c, s = math.cos(win.roll), math.sin(win.roll)
        cue = (c * dx + s * dy, c * dy - s * dx - MOUTH_RISE * found.mouth)
        self._last_cue = (frame.index, cue)
        if last is None or last[0] != frame.index - 1:
            return cue
        return (cue[0] + last[1][0]) / 2, (cue[1] + last[1][1]) / 2

    def stage_ms(self) -> dict[str, float]:
        """Mean milliseconds per frame and stage ("detect" includes the per-frame crop)."""
        n = max(self.frames_timed, 1)
        return {s: 1e3 * self.timings[s] / n for s in STAGES if s in self.timings}


def _adopt(box: Box, window: Window | None) -> Window:
    """The window after a whole-frame detection: a lost face, or a window that drifted off the
    face (its centre over half a face width from the box's), starts at the box; a tracked one
    keeps its place and roll and takes the box's size."""
    cx, cy = box.centre
    if window is None or math.hypot(window.cx - cx, window.cy - cy) > 0.5 * box.width:
        return Window(cx, cy, 0.0 if window is None else window.roll, box.width)
    return Window(window.cx, window.cy, window.roll, box.width)


def _kept(new: float, old: float) -> float:
    """`new` where it is finite (the window held some face), else `old`."""
    return new if math.isfinite(new) else old


def _eye_roll(roll: float, eye: float) -> float:
    """The roll: the mean of the outline's and the eye line's where they agree (the eye line
    within EYE_AGREES), else the outline's."""
    if not math.isfinite(eye) or abs(eye - roll) > EYE_AGREES:
        return roll
    return 0.5 * (roll + eye)


def _asin(x: float) -> float:
    return math.asin(max(-1.0, min(1.0, x)))
