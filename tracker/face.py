"""The face method: a head tracker for a person in view from the first frame (no empty scene).

Per face: find it once with a detector (tracker.face_detect), learn its colour (a CrCb ratio
histogram, tracker.face_colour), then per frame back-project the colour into a face
probability map and follow the face with an elliptical search window that moves, turns and
keeps the face's size (CAMShift-style mean shift), and take the **image moments** of the map
inside the window (tracker.moments):

- roll: the orientation of the map's second moments (Eq. 6), clockwise on screen;
- turn and nod: the face centroid's offset from the calibrated neutral, in face widths, in
  the head's upright frame: a head turns and nods about the neck, behind the face, so the
  face moves sideways when the nose turns and down when it nods (`TURN_FULL`, `NOD_FULL`).

Everything per pixel (colour conversion, the lookup, the window's moments) is batched torch:
the window iterations run on the whole batch at once, all frames starting from the last
frame's window, with a first, broad pass that catches a head that moved. The face is detected
again every `REDETECT_EVERY` frames (its size, and a check that the window still holds it),
and on every frame once it is lost (the window's face density fell under `LOST_DENSITY` of the
learnt one): the person left, and is found again when they come back. A measure that cannot
be trusted on a frame (the window cut by the frame's edge, half the face missing or a hand
over it, a roll jump) is held at its last trusted value, and the Observation says so.
"""

from __future__ import annotations

import math
import time
from collections import defaultdict
from dataclasses import dataclass

import cv2
import numpy as np
import torch

from snhc.tracker.baps import head_mask, head_values
from snhc.tracker.capture import Frame
from snhc.tracker.face_colour import ColourModel, colour_index
from snhc.tracker.face_detect import Box, detect_face, locate_face
from snhc.tracker.moments import moments_from_rows, power_table, row_table, shape_from_moments
from snhc.tracker.pipeline import Observation, TrackerConfig
from snhc.tracker.smoothing import OneEuroFilter

STAGES = ("colour", "window", "detect", "bap")
AXES = (0.6, 0.75)  # search window's semi-axes (across, along the face) in face widths
BROAD = 1.6  # the first pass's window, times the normal one (a head that moved)
ITERATIONS = 4  # mean-shift passes after the broad one
LOST_DENSITY = 0.35  # face probability per window pixel, times the learnt one: below, lost
CROWDED = 1.6  # above this times the learnt density a hand or a neck is in the window
ROLL_JUMP = math.radians(20.0)  # a roll change per frame no head makes: not trusted
REDETECT_EVERY = 50  # frames between detector runs while the face is tracked
TURN_FULL = 0.5  # centroid shift (face widths) of a 90° turn: fitted on the webcam clips
NOD_FULL = 0.5  # centroid shift (face widths) of a 90° nod: fitted on the webcam clips


@dataclass
class Window:
    """The search window: centre (px), clockwise roll (rad), face width (px)."""

    cx: float
    cy: float
    roll: float
    width: float


class FaceTracker:
    """Stateful face-method tracker with `Tracker`'s interface: `process(frames)` in order."""

    def __init__(self, config: TrackerConfig | None = None, keep_masks: bool = False) -> None:
        self.config = config or TrackerConfig()
        self.keep_masks = keep_masks  # attach the probability map and window to Observations
        w, h = self.config.size
        self._xp, self._yp = power_table(w), power_table(h)
        self._xs = torch.arange(w, dtype=torch.float32)
        self._ys = torch.arange(h, dtype=torch.float32)
        self.timings: dict[str, float] = defaultdict(float)
        self.frames_timed = 0
        self._filter = OneEuroFilter(self.config.min_cutoff, self.config.beta)
        self.relearn()

    # -- state ----------------------------------------------------------------------------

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
        """Take the next `calibration_frames` tracked frames as the neutral head: where the
        face sits (turn and nod zero) and, with `roll`, the roll that counts as upright."""
        self._calib: list[tuple[float, float, float]] = []
        self._calib_roll = roll
        self._neutral: tuple[float, ...] | None = None
        if roll:
            self.roll_zero = 0.0
        self._held = (0.0, 0.0, 0.0)  # last trusted roll, turn, nod
        self._filter.reset()

    # -- per batch ------------------------------------------------------------------------

    @torch.inference_mode()
    def process(self, frames: list[Frame]) -> list[Observation]:
        """Analyse frames in order; one Observation per frame."""
        out: list[Observation] = []
        if not frames:
            return out
        clock = time.perf_counter
        t0 = clock()
        images = torch.from_numpy(np.stack([f.image for f in frames]))
        colours = colour_index(images)
        self.timings["colour"] += clock() - t0
        i = 0
        while i < len(frames):
            if self._window is None or self._since_detect >= REDETECT_EVERY:
                self._detect(frames[i], images[i])
                if self._window is None:
                    out.append(Observation(frames[i].index, frames[i].t, False))
                    i += 1
                    continue
            # track until the next planned detection or the end of the batch
            j = min(len(frames), i + max(1, REDETECT_EVERY - self._since_detect))
            done = self._track(frames[i:j], colours[i:j])
            out += done
            i += len(done)
        self.frames_timed += len(frames)
        return out

    def _detect(self, frame: Frame, image: torch.Tensor) -> None:
        """Run the detector: (re)start the window there, learning the colour if it is new."""
        t0 = time.perf_counter()
        box = detect_face(frame.image)
        self._since_detect = 0
        if box is not None:
            if self._model is None:
                w, h = self.config.size
                x0, y0 = max(0, int(box.x0)), max(0, int(box.y0))
                x1, y1 = min(w, math.ceil(box.x1)), min(h, math.ceil(box.y1))
                self._model = ColourModel.learn(image, (x0, y0, x1, y1))
            self._window = self._adopt(box, self._window)
        self.timings["detect"] += time.perf_counter() - t0

    @staticmethod
    def _adopt(box: Box, window: Window | None) -> Window:
        """The window after a detection: a lost face, or a window that drifted off the face
        (its centre over half a face width from the box's), starts at the box; a tracked one
        keeps its place and roll and takes the box's size."""
        cx, cy = box.centre
        if window is None or math.hypot(window.cx - cx, window.cy - cy) > 0.5 * box.width:
            return Window(cx, cy, 0.0 if window is None else window.roll, box.width)
        return Window(window.cx, window.cy, window.roll, box.width)

    def _track(self, frames: list[Frame], colours: torch.Tensor) -> list[Observation]:
        """Follow the window through `frames` (all starting from the last window); stops after
        the first frame on which the face is lost (the caller detects again)."""
        assert self._model is not None and self._window is not None
        t0 = time.perf_counter()
        prob = self._model.probability(colours)
        n = len(frames)
        win = self._windows([self._window] * n)
        shape, mass = self._moments(prob, win, BROAD)
        win[:, 0], win[:, 1] = _keep(shape.cx, win[:, 0]), _keep(shape.cy, win[:, 1])
        for _ in range(ITERATIONS):
            shape, mass = self._moments(prob, win, 1.0)
            win[:, 0], win[:, 1] = _keep(shape.cx, win[:, 0]), _keep(shape.cy, win[:, 1])
            win[:, 2] = _keep(shape.roll, win[:, 2])
        density = (mass / self._area(self._window.width)).tolist()
        if self._density == 0.0:  # the first frame of a new face: its density is the norm
            self._density = max(density[0], 1e-6)
        edge = self._on_edge(win).tolist()
        t1 = time.perf_counter()
        out = []
        for k, frame in enumerate(frames):
            cx, cy, roll, width = win[k].tolist()
            ratio = density[k] / self._density
            if ratio < LOST_DENSITY:
                out.append(Observation(frame.index, frame.t, False, area=int(mass[k])))
                self._window = None  # lost: detect on the next frame
                break
            self._window = Window(cx, cy, roll, width)
            obs = self._finish(frame, self._window, ratio, bool(edge[k]), float(mass[k]))
            if self.keep_masks:
                obs.fg = (prob[k] >= 0.5).numpy()
                obs.person = self._inside(win[k : k + 1], 1.0)[0].numpy()
            out.append(obs)
        self._since_detect += len(out)
        t2 = time.perf_counter()
        self.timings["window"] += t1 - t0
        self.timings["bap"] += t2 - t1
        return out

    # -- the window's moments -------------------------------------------------------------

    def _windows(self, windows: list[Window]) -> torch.Tensor:
        """(n, 4) float32 tensor of cx, cy, roll, width."""
        return torch.tensor([[w.cx, w.cy, w.roll, w.width] for w in windows],
                            dtype=torch.float32)

    @staticmethod
    def _area(width: float) -> float:
        return math.pi * AXES[0] * AXES[1] * width * width

    def _inside(self, win: torch.Tensor, scale: float,
                box: tuple[int, int, int, int] | None = None) -> torch.Tensor:
        """(n, h, w) bool: the pixels inside each rotated elliptical window, over `box`
        (x0, y0, x1, y1; the whole frame by default)."""
        x0, y0, x1, y1 = box or (0, 0, *self.config.size)
        dx = self._xs[x0:x1].view(1, 1, -1) - win[:, 0].view(-1, 1, 1)
        dy = self._ys[y0:y1].view(1, -1, 1) - win[:, 1].view(-1, 1, 1)
        c, s = torch.cos(win[:, 2]).view(-1, 1, 1), torch.sin(win[:, 2]).view(-1, 1, 1)
        a = (AXES[0] * scale * win[:, 3]).view(-1, 1, 1)
        b = (AXES[1] * scale * win[:, 3]).view(-1, 1, 1)
        u, v = (c * dx + s * dy) / a, (c * dy - s * dx) / b
        return u * u + v * v <= 1.0

    def _box(self, win: torch.Tensor, scale: float) -> tuple[int, int, int, int]:
        """The pixels every window of the batch can reach (x0, y0, x1, y1), in the frame."""
        w, h = self.config.size
        r = AXES[1] * scale * win[:, 3]
        x0, y0 = (win[:, 0] - r).min().item(), (win[:, 1] - r).min().item()
        x1, y1 = (win[:, 0] + r).max().item(), (win[:, 1] + r).max().item()
        x0, y0 = max(0, min(w - 1, math.floor(x0))), max(0, min(h - 1, math.floor(y0)))
        x1, y1 = max(x0 + 1, min(w, math.ceil(x1) + 1)), max(y0 + 1, min(h, math.ceil(y1) + 1))
        return x0, y0, x1, y1

    def _moments(self, prob: torch.Tensor, win: torch.Tensor, scale: float):
        """Moments of the probability map inside each window: (Shape, (n,) mass). Only the
        batch's reach of the windows is read (`_box`)."""
        x0, y0, x1, y1 = box = self._box(win, scale)
        masked = prob[:, y0:y1, x0:x1] * self._inside(win, scale, box)
        rows = row_table(masked, self._xp[x0:x1])
        m = moments_from_rows(rows, self._yp[y0:y1])
        return shape_from_moments(m), m[:, 0, 0]

    def _on_edge(self, win: torch.Tensor) -> torch.Tensor:
        """(n,) bool: the window reaches past the frame's edge (the face is cut)."""
        w, h = self.config.size
        r = AXES[1] * win[:, 3]
        return ((win[:, 0] - r < 0) | (win[:, 0] + r > w) | (win[:, 1] - r < 0)
                | (win[:, 1] + r > h))

    # -- per frame ------------------------------------------------------------------------

    def _finish(self, frame: Frame, win: Window, ratio: float, edge: bool,
                mass: float) -> Observation:
        """Calibration, the measures, holding, the filter and BAP values for one frame."""
        obs = Observation(frame.index, frame.t, True, area=int(mass), cx=win.cx, cy=win.cy,
                          theta=win.roll - math.pi / 2, head_cx=win.cx, head_cy=win.cy,
                          roll=win.roll, ratio=ratio)
        cues = self._cues(frame, win)
        self._cues_seen = cues
        if self._neutral is None and cues is not None:
            self._calib.append((*cues, win.roll))
            if len(self._calib) >= self.config.calibration_frames:
                *neutral, r = np.median(np.array(self._calib), axis=0).tolist()
                self._neutral = tuple(neutral)
                if self._calib_roll:
                    self.roll_zero = float(r)
        obs.roll = win.roll - self.roll_zero
        turn, nod = self._held[1], self._held[2]
        located = cues is not None
        if self._neutral is not None:
            obs.calibrated = True
            if located:
                du, dv = (c - n for c, n in zip(cues, self._neutral, strict=True))
                turn, nod = _asin(-du / TURN_FULL), _asin(dv / NOD_FULL)
        trusted = not edge and ratio <= CROWDED
        roll_ok = trusted and abs(obs.roll - self._held[0]) <= ROLL_JUMP
        roll = obs.roll if roll_ok else self._held[0]
        face_ok = trusted and located
        turn = turn if face_ok else self._held[1]
        nod = nod if face_ok else self._held[2]
        obs.roll_held, obs.turn_held, obs.nod_held = not roll_ok, not face_ok, not face_ok
        obs.turn, obs.nod = turn, nod
        self._held = (roll, turn, nod)
        mirrored = self.config.mirrored
        obs.raw = head_values(roll, turn, mirrored, nod_down=nod)
        f_roll, f_turn, f_nod = self._filter(frame.t, [roll, turn, nod])
        obs.values = head_values(float(f_roll), float(f_turn), mirrored, nod_down=float(f_nod))
        obs.mask = head_mask(nod=True)
        return obs

    def _cues(self, frame: Frame, win: Window) -> tuple[float, float] | None:
        """Where the detector puts the face (its eyes, nose and mouth) against the colour
        moments' centroid, in face widths in the head's upright frame (u to image-right, v
        down): the face's features turn and nod with the nose, the skin outline much less."""
        grey = cv2.cvtColor(frame.image, cv2.COLOR_BGR2GRAY)
        found = locate_face(grey, win.cx, win.cy, win.roll, win.width)
        if found is None:
            return None
        dx, dy = (found[0] - win.cx) / win.width, (found[1] - win.cy) / win.width
        c, s = math.cos(win.roll), math.sin(win.roll)
        return c * dx + s * dy, c * dy - s * dx

    def stage_ms(self) -> dict[str, float]:
        """Mean milliseconds per frame and stage."""
        n = max(self.frames_timed, 1)
        return {s: 1e3 * self.timings[s] / n for s in STAGES if s in self.timings}


def _keep(new: torch.Tensor, old: torch.Tensor) -> torch.Tensor:
    """`new` where it is finite (the window held some face), else `old`."""
    return torch.where(torch.isfinite(new), new.to(old.dtype), old)


def _asin(x: float) -> float:
    return math.asin(max(-1.0, min(1.0, x)))
