"""The tracker: reference phase, then per frame mask → region → moments → head → BAPs.

`Tracker.process(frames)` takes any number of frames at once; the tensor stages (mask,
cleanup, moments, head) run on the whole batch, the per-frame tail (calibration, One-Euro
filter, BAP values) is a few scalar operations. Offline code feeds batches; a live camera
feeds one frame at a time. Per-stage time is accumulated in `timings`.
"""

from __future__ import annotations

import math
import time
from collections import defaultdict
from dataclasses import dataclass, field

import numpy as np
import torch

from snhc.content.errors import ConfigError
from snhc.tracker.background import (
    DEFAULT_ADAPT,
    DEFAULT_ALPHA,
    DEFAULT_SIGMA_FLOOR,
    MAX_FRAMES,
    BackgroundModel,
    foreground,
)
from snhc.tracker.baps import head_mask, head_values
from snhc.tracker.capture import DEFAULT_SIZE, MAX_PIXELS, MAX_SIDE, Frame
from snhc.tracker.head import measure_head
from snhc.tracker.moments import moments_from_rows, power_table, row_table, shape_from_moments
from snhc.tracker.regions import DEFAULT_MIN_AREA, person_region
from snhc.tracker.smoothing import DEFAULT_BETA, DEFAULT_MIN_CUTOFF, OneEuroFilter

STAGES = ("capture", "mask", "cleanup", "moments", "eyes", "bap")
STILL = 0.01  # calibration frames: the silhouette centroid moves under 1% of the width
ADAPT_EVERY = 32  # frames between refreshes of the adapted background (a batch's worth)
TURN_FULL = 0.028  # head width asymmetry (Eq. 8) of a 90° turn: fitted on the composite
FACE_AT = 0.42  # the face's centre: this share of the way from the head centroid to the neck
FACE_SIZE = 1.45  # the face box's side in head centroid - neck distances (composite: 1.35-1.5)


@dataclass
class TrackerConfig:
    size: tuple[int, int] = DEFAULT_SIZE
    reference_frames: int = 150  # the paper's N
    alpha: float = DEFAULT_ALPHA  # Eq. 3 threshold in reference deviations
    sigma_floor: float = DEFAULT_SIGMA_FLOOR  # grey levels
    min_area: float = DEFAULT_MIN_AREA  # fraction of the frame
    calibration_frames: int = 10  # still frames with a person that define the Default Ratio
    turn_full: float = TURN_FULL
    mirrored: bool = False  # the image is a mirror ("selfie") view
    min_cutoff: float = DEFAULT_MIN_CUTOFF  # One-Euro
    beta: float = DEFAULT_BETA
    adapt: float = DEFAULT_ADAPT  # selective running average: background update per frame
    eye_line: bool = True  # background method: roll from the eye line where the face shows

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ConfigError (with `.field` set) for a setting out of range or not finite; call
        it again after changing fields."""
        w, h = self.size
        for name, value, lo in (("width", w, 16), ("height", h, 16)):
            if not isinstance(value, int) or not lo <= value <= MAX_SIDE:
                raise _bad("size", f"{name} must be an integer within {lo}..{MAX_SIDE}, "
                           f"got {value!r}")
        if w * h > MAX_PIXELS:
            raise _bad("size", f"must be at most {MAX_PIXELS} pixels (1920x1080), got {w}x{h}")
        _check_int(self, "reference_frames", 1, MAX_FRAMES)
        _check_int(self, "calibration_frames", 1, 10_000)
        _check_real(self, "alpha", 0, 1e3, low_open=True)
        _check_real(self, "sigma_floor", 0, 255)
        _check_real(self, "min_area", 0, 1, low_open=True)
        _check_real(self, "turn_full", 0, 1, low_open=True)
        _check_real(self, "min_cutoff", 0, 1e3, low_open=True)
        _check_real(self, "beta", 0, 1e3)
        _check_real(self, "adapt", 0, 1, high_open=True)


def _bad(field_name: str, reason: str) -> ConfigError:
    """A ConfigError naming the field (the CLI renames it to its option)."""
    exc = ConfigError(f"{field_name}: {reason}")
    exc.field, exc.reason = field_name, reason  # type: ignore[attr-defined]
    return exc


def _check_int(config: TrackerConfig, name: str, lo: int, hi: int) -> None:
    value = getattr(config, name)
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise _bad(name, f"must be an integer within {lo}..{hi}, got {value!r}")


def _check_real(config: TrackerConfig, name: str, lo: float, hi: float,
                low_open: bool = False, high_open: bool = False) -> None:
    value = getattr(config, name)
    ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    ok = ok and (value > lo if low_open else value >= lo) and (value < hi if high_open
                                                              else value <= hi)
    if not ok:
        span = f"{'(' if low_open else '['}{lo:g}, {hi:g}{')' if high_open else ']'}"
        raise _bad(name, f"must be a finite number in {span}, got {value!r}")


@dataclass
class Observation:
    """One analysed frame. Angles in radians, camera view; positions in analysis pixels."""

    frame: int
    t: float
    found: bool
    area: int = 0
    cx: float = math.nan  # whole silhouette centroid (Eq. 5)
    cy: float = math.nan
    theta: float = math.nan  # whole silhouette orientation (Eq. 6)
    head_cx: float = math.nan
    head_cy: float = math.nan
    neck_x: float = math.nan
    neck_y: float = math.nan
    roll: float = math.nan  # clockwise on screen, raw
    ratio: float = math.nan  # head width left/right of its centroid
    turn: float = math.nan  # nose towards image-left, raw (Eq. 8)
    calibrated: bool = False  # the Default Ratio is known
    nod: float = math.nan  # face method: nose down, raw (the background method has none)
    roll_held: bool = False  # face method: roll not trusted on this frame, the last trusted
    turn_held: bool = False  # value is given instead (likewise turn and nod)
    nod_held: bool = False
    held_reason: str = ""  # face method: why a measure is held ("lost", "cut by the frame", ...)
    raw: np.ndarray | None = None  # (296,) int64 BAP values from the raw angles
    values: np.ndarray | None = None  # (296,) int64 BAP values after the One-Euro filter
    mask: np.ndarray = field(default_factory=head_mask)
    fg: np.ndarray | None = None  # (H, W) bool foreground mask, when the tracker keeps masks
    person: np.ndarray | None = None  # (H, W) bool chosen region, when the tracker keeps masks
    points: np.ndarray | None = None  # face method, kept with the masks: (3, 2) eyes and nose


def _eye_tracker(config: TrackerConfig, keep_masks: bool):
    """The face method's tracker measuring the eye line's own angle (no neutral roll), or None
    where it is not installed."""
    from snhc.tracker.method import face_tracker_class

    cls = face_tracker_class()
    return None if cls is None else cls(config, keep_masks=keep_masks, neutral_roll=False)


def turn_angle(ratio: float, default_ratio: float, turn_full: float = TURN_FULL) -> float:
    """Eq. 8: a head turned towards image-left is wider left of its centroid than at neutral.

    The asymmetry d = (r − DR)/(r + DR) of the width ratio r against the Default Ratio DR
    decides the side (d > 0: nose to image-left) and gives the angle asin(d / d₉₀).
    """
    d = (ratio - default_ratio) / (ratio + default_ratio)
    return math.asin(max(-1.0, min(1.0, d / turn_full)))


class Tracker:
    """Stateful head tracker: feed frames in order (`process`), read `Observation`s."""

    subject = "person"  # what it looks for (the run's summary and errors say it)
    measures = ("roll", "turn")

    def __init__(self, config: TrackerConfig | None = None, keep_masks: bool = False) -> None:
        self.config = config or TrackerConfig()
        self.keep_masks = keep_masks  # attach the masks to each Observation (debug video)
        w, h = self.config.size
        self.background = BackgroundModel(h, w)
        self._bounds: tuple[torch.Tensor, torch.Tensor] | None = None
        self._scratch: dict = {}  # the mask's buffers, reused from batch to batch
        self._xp, self._yp = power_table(w), power_table(h)
        self.timings: dict[str, float] = defaultdict(float)
        self.frames_timed = 0
        self._filter = OneEuroFilter(self.config.min_cutoff, self.config.beta)
        self.roll_zero = 0.0  # measured roll that counts as upright
        self.tracked = 0  # frames analysed after the reference phase (the adaptation's clock)
        self._eyes = _eye_tracker(self.config, keep_masks) if self.config.eye_line else None
        self.recalibrate(roll=False)

    def relearn(self) -> None:
        """Learn the empty scene again: the next `reference_frames` frames are the reference
        (the live B key), then a new neutral."""
        self.background.reset()
        self._bounds = None
        self.tracked = 0
        if self._eyes is not None:
            self._eyes.relearn()
        self.recalibrate(roll=True)

    @property
    def reference_done(self) -> bool:
        return self.background.n >= self.config.reference_frames

    @property
    def _frames(self) -> int:
        """Frames since the reference phase began (the adaptation's clock)."""
        return self.background.n + self.tracked

    @property
    def reference_needed(self) -> int:
        return max(0, self.config.reference_frames - self.background.n)

    def recalibrate(self, roll: bool = True) -> None:
        """Take the next frames with a person as neutral: the Default Ratio, and (with `roll`)
        the roll that counts as upright from now on."""
        self._calib_ratios: list[float] = []
        self._calib_rolls: list[float] = []
        self._calib_roll = roll
        self._last_seen: tuple[int, float, float] | None = None
        self.default_ratio: float | None = None
        self._filter.reset()

    @torch.inference_mode()
    def process(self, frames: list[Frame]) -> list[Observation]:
        """Analyse frames in order. Frames used as reference give no observation."""
        if not frames:
            return []
        images = torch.from_numpy(np.stack([f.image for f in frames]))
        take = min(self.reference_needed, len(frames))
        if take:
            self.background.add(images[:take])
            frames, images = frames[take:], images[take:]
        if not frames:
            return []
        if not self.config.adapt:
            return self._track(frames, images)
        # the background adapts every ADAPT_EVERY frames counted from the start of the
        # reference phase, so the result does not depend on how frames are batched (and
        # batches of ADAPT_EVERY are never split)
        out: list[Observation] = []
        while frames:
            n = ADAPT_EVERY - self._frames % ADAPT_EVERY
            out += self._track(frames[:n], images[:n])
            frames, images = frames[n:], images[n:]
        return out

    def _track(self, frames: list[Frame], images: torch.Tensor) -> list[Observation]:
        cfg = self.config
        if self._bounds is None or (cfg.adapt and self._frames % ADAPT_EVERY == 0):
            self._bounds = self.background.thresholds(cfg.alpha, cfg.sigma_floor)
        clock = time.perf_counter
        t0 = clock()
        fg = foreground(images, *self._bounds, self._scratch)
        t1 = clock()
        regions = person_region(fg, cfg.min_area)
        first = self._frames
        self.tracked += len(frames)
        if cfg.adapt:
            self.background.accumulate(images, regions.covered_any, first)
            if self._frames % ADAPT_EVERY == 0:  # a chunk ends
                self.background.adapt(cfg.adapt)
        t2 = clock()
        y0, y1, x0, x1 = regions.box  # later stages see only the person's box
        person = regions.crop.to(torch.float32)
        rows = row_table(person, self._xp[x0:x1])
        whole = shape_from_moments(moments_from_rows(rows, self._yp[y0:y1]))
        head = measure_head(regions.crop, origin=(x0, y0), shape=regions.shape)
        t3 = clock()
        cols = {k: v.tolist() for k, v in {
            "found": regions.found, "area": regions.area, "cx": whole.cx, "cy": whole.cy,
            "theta": whole.theta, "head_cx": head.cx, "head_cy": head.cy, "neck_x": head.neck_x,
            "neck_y": head.neck_y, "roll": head.roll, "ratio": head.ratio}.items()}
        eyes = self._eye_line(frames, cols, regions) if self._eyes is not None else None
        t4 = clock()
        out = []
        for i, f in enumerate(frames):
            m = {k: v[i] for k, v in cols.items()}
            eye = eyes[i] if eyes is not None else None
            if eye is not None:  # the eye line, where the face shows (see _eye_line)
                m["roll"] = eye.roll
            out.append(self._finish(f, m, eye))
            if eye is not None and out[-1].found:
                out[-1].points = eye.points
        if self.keep_masks:
            fg = fg.clone()  # the scratch buffer is overwritten by the next batch
            for obs, fg_i, person_i in zip(out, fg.numpy(), regions.person.numpy(), strict=True):
                obs.fg, obs.person = fg_i, person_i
        t5 = clock()
        for stage, dt in zip(STAGES[1:], (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4),
                             strict=True):
            self.timings[stage] += dt
        self.frames_timed += len(frames)
        return out

    def _eye_line(self, frames: list[Frame], cols: dict, regions) -> list[Observation | None]:
        """Per frame, the face method's measurement of the person's face (tracker.face), where
        its roll is trusted and its eyes lie on the person's region; else None. The face is
        looked for where the silhouette's head says (`FACE_AT`, `FACE_SIZE`): the silhouette
        finds the person, the eye line measures the roll (it follows the face's own tilt, which
        the outline of head and hair follows only in part; docs/tracker.md)."""
        from snhc.tracker.face import Hint

        assert self._eyes is not None
        self._eyes.keep_masks = self.keep_masks  # the debug video draws the eye line
        hints: list[Hint | None] = []
        for k in range(len(frames)):
            hx, hy, nx, ny, roll = (cols[c][k] for c in ("head_cx", "head_cy", "neck_x",
                                                         "neck_y", "roll"))
            ok = cols["found"][k] and all(map(math.isfinite, (hx, hy, nx, ny, roll)))
            reach = math.hypot(nx - hx, ny - hy) if ok else 0.0
            hints.append(Hint(hx + FACE_AT * (nx - hx), hy + FACE_AT * (ny - hy), roll,
                              FACE_SIZE * reach) if reach > 0 else None)
        out: list[Observation | None] = []
        for k, obs in enumerate(self._eyes.process(frames, hints)):
            seen = obs.found and not obs.roll_held and hints[k] is not None
            out.append(obs if seen and regions.covers(k, obs.head_cx, obs.head_cy) else None)
        return out

    def _finish(self, frame: Frame, m: dict, eye: Observation | None = None) -> Observation:
        """Calibration, Eq. 8, the filter and BAP values for one frame's measurements (the
        turn the face's, `eye`, where it shows and has its neutral)."""
        if not m["found"] or not math.isfinite(m["roll"]) or not math.isfinite(m["ratio"]):
            return Observation(frame.index, frame.t, False, area=int(m["area"]))
        obs = Observation(frame.index, frame.t, True, **{k: v for k, v in m.items()
                                                          if k != "found"})
        still = self._still(obs)
        if self.default_ratio is None and still:
            self._calib_ratios.append(obs.ratio)
            self._calib_rolls.append(obs.roll)
            if len(self._calib_ratios) >= self.config.calibration_frames:
                self.default_ratio = float(np.median(self._calib_ratios))
                if self._calib_roll:
                    self.roll_zero = float(np.median(self._calib_rolls))
        obs.roll -= self.roll_zero
        if self.default_ratio is not None:
            obs.calibrated = True
            obs.turn = turn_angle(obs.ratio, self.default_ratio, self.config.turn_full)
            if eye is not None and eye.calibrated and not eye.turn_held:
                obs.turn = eye.turn
        turn = obs.turn if obs.calibrated else 0.0
        obs.raw = head_values(obs.roll, turn, self.config.mirrored)
        roll_f, turn_f = self._filter(frame.t, [obs.roll, turn])
        obs.values = head_values(float(roll_f), float(turn_f), self.config.mirrored)
        return obs

    def _still(self, obs: Observation) -> bool:
        """The person barely moved since the last frame with a person (a neutral pose is
        held still; someone walking in is not neutral)."""
        last, self._last_seen = self._last_seen, (obs.frame, obs.cx, obs.cy)
        if last is None or obs.frame - last[0] > 2:
            return False
        limit = STILL * self.config.size[0] * (obs.frame - last[0])
        return math.hypot(obs.cx - last[1], obs.cy - last[2]) <= limit

    def stage_ms(self) -> dict[str, float]:
        """Mean milliseconds per tracked frame and stage ("eyes": the eye line)."""
        n = max(self.frames_timed, 1)
        return {s: 1e3 * self.timings[s] / n for s in STAGES if s in self.timings}
