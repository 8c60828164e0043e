"""Tracker speed: the torch pipeline against the same pipeline written with OpenCV.

  OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_tracker.py [--frames 120] [--repeat 3]

Same process, same real frames (Wallflower MovedObject: reference 487-636, John from 637 on,
upscaled for 640x480), one thread each (torch.set_num_threads(1), cv2.setNumThreads(1)).
Stages, as the issue names them:

- background model: per-pixel running S and Sq over the 150 reference frames
  (torch: tensor sums; OpenCV: cv2.accumulate + cv2.accumulateSquare);
- core = foreground mask (Eq. 3) + noise removal / person region + silhouette moments
  (torch: uint8 thresholds, block grid labelling, matmul moments; OpenCV: cv2.inRange,
  findContours + contourArea + drawContours, cv2.moments);
- head = neck, rotation-normalised roll and the turn ratio (torch: weighted points;
  OpenCV: warpAffine + reduce + moments per pass, neck rule in numpy).

Prints milliseconds per frame for one frame at a time (the live case), torch in batches of
32 (a whole video offline), and the ratios torch / OpenCV (below 1: torch is faster).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
REPO = Path(__file__).resolve().parent.parent

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

from snhc.tracker.background import BackgroundModel, foreground  # noqa: E402
from snhc.tracker.head import ITERATIONS, measure_head  # noqa: E402
from snhc.tracker.moments import moments_from_rows, power_table, row_table  # noqa: E402
from snhc.tracker.regions import person_region  # noqa: E402

ALPHA, FLOOR, MIN_AREA = 4.0, 2.0, 0.02
WALLFLOWER = "video/wallflower/MovedObject_b00000-b00900_ffv1.avi"


def load_frames(data: Path, n: int, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    cap = cv2.VideoCapture(str(data / WALLFLOWER))
    for _ in range(487):
        cap.grab()
    frames = []
    for _ in range(150 + n):
        ok, f = cap.read()
        if not ok:
            break
        frames.append(f if f.shape[1] == size[0] else cv2.resize(f, size, cv2.INTER_LINEAR))
    frames = np.stack(frames)
    return frames[:150], frames[150:]


# -- the OpenCV peer ---------------------------------------------------------------------
class OpenCvTracker:
    def __init__(self, reference: np.ndarray) -> None:
        s = np.zeros(reference.shape[1:], np.float64)
        sq = np.zeros_like(s)
        for f in reference:
            cv2.accumulate(f, s)
            cv2.accumulateSquare(f, sq)
        n = len(reference)
        mean = s / n
        band = ALPHA * np.maximum(np.sqrt(np.maximum(sq / n - mean * mean, 0)), FLOOR)
        self.lo = np.clip(np.ceil(mean - band), 0, 255).astype(np.uint8)
        self.hi = np.clip(np.floor(mean + band), 0, 255).astype(np.uint8)

    def core(self, img: np.ndarray):
        fg = cv2.bitwise_not(cv2.inRange(img, self.lo, self.hi))
        contours, _ = cv2.findContours(fg, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        if not contours:
            return None, None
        areas = [cv2.contourArea(c) for c in contours]
        k = int(np.argmax(areas))
        if areas[k] < MIN_AREA * fg.size:
            return None, None
        person = np.zeros_like(fg)
        cv2.drawContours(person, contours, k, 255, cv2.FILLED)
        person &= fg
        return person, cv2.moments(person, binaryImage=True)

    def head(self, person: np.ndarray) -> float:
        f = max(1, math.ceil(person.shape[1] / 160))
        small = cv2.resize(person, None, fx=1 / f, fy=1 / f, interpolation=cv2.INTER_AREA)
        roll, centre = 0.0, None
        for _ in range(1 + ITERATIONS):
            img = small
            if centre is not None:
                m = cv2.getRotationMatrix2D(centre, math.degrees(roll), 1.0)
                img = cv2.warpAffine(small, m, small.shape[::-1], flags=cv2.INTER_LINEAR)
            widths = cv2.reduce(img, 1, cv2.REDUCE_SUM, dtype=cv2.CV_32S).ravel() / 255.0
            top, neck = _neck(widths)
            mom = cv2.moments(img[top:neck])
            if mom["m00"] == 0:
                break
            hx, hy = mom["m10"] / mom["m00"], top + mom["m01"] / mom["m00"]
            row = img[neck].astype(np.float64)
            nx = (row * np.arange(row.size)).sum() / max(row.sum(), 1e-9)
            roll += math.atan2(hx - nx, max(neck - hy, 1e-6))
            centre = centre or (hx, hy)
        return roll


def _neck(widths: np.ndarray) -> tuple[int, int]:
    """The chin rule of tracker.head.find_neck, in numpy (the peer's neck)."""
    smooth = np.convolve(widths, np.ones(3) / 3, mode="same")
    inside = np.flatnonzero(smooth >= 2)
    if inside.size == 0:
        return 0, 1
    top, bottom = int(inside[0]), int(inside[-1])
    run = np.maximum.accumulate(smooth)
    y = np.arange(smooth.size)
    chin = np.flatnonzero((smooth < 0.85 * run) & (y > top + 2) & (run >= 4))
    if chin.size:
        c = int(chin[0])
        wide = np.flatnonzero((y > c) & (smooth > 1.3 * run[c]))
        if wide.size:
            return top, c + int(np.argmin(smooth[c : wide[0]]))
    return top, top + max(1, round(0.3 * (bottom - top + 1)))


# -- the torch pipeline ------------------------------------------------------------------
class TorchTracker:
    def __init__(self, reference: np.ndarray) -> None:
        h, w = reference.shape[1:3]
        self.model = BackgroundModel(h, w)
        self.model.add(torch.from_numpy(reference))
        self.lo, self.hi = self.model.thresholds(ALPHA, FLOOR)
        self.xp, self.yp = power_table(w), power_table(h)
        self.scratch: dict = {}

    def core(self, frames: torch.Tensor):
        """As tracker.pipeline.Tracker: the moments and the head see the person's box only."""
        regions = person_region(foreground(frames, self.lo, self.hi, self.scratch), MIN_AREA)
        y0, y1, x0, x1 = regions.box
        person = regions.crop.to(torch.float32)
        moments = moments_from_rows(row_table(person, self.xp[x0:x1]), self.yp[y0:y1])
        return (regions.crop, (x0, y0), regions.shape), moments

    def head(self, item):
        person, origin, shape = item
        return measure_head(person, origin=origin, shape=shape)


def per_frame_ms(fn, items, repeat: int, frames: int) -> float:
    """Best over `repeat` runs of fn over all items, in ms per frame (items hold `frames`)."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for item in items:
            fn(item)
        best = min(best, time.perf_counter() - t0)
    return 1e3 * best / frames


def bench(data: Path, size: tuple[int, int], n: int, repeat: int) -> list[str]:
    reference, frames = load_frames(data, n, size)
    t0 = time.perf_counter()
    cv = OpenCvTracker(reference)
    cv_bg = time.perf_counter() - t0
    t0 = time.perf_counter()
    th = TorchTracker(reference)
    th_bg = time.perf_counter() - t0
    singles = [torch.from_numpy(f[None]) for f in frames]
    batches = [torch.from_numpy(frames[i : i + 32]) for i in range(0, len(frames), 32)]
    cv_persons = [cv.core(f)[0] for f in frames]
    cv_persons = [p for p in cv_persons if p is not None]
    th_single = [th.core(x)[0] for x in singles]
    th_batch = [th.core(x)[0] for x in batches]
    n = len(frames)
    rows = {
        "core": (per_frame_ms(cv.core, frames, repeat, n),
                 per_frame_ms(th.core, singles, repeat, n),
                 per_frame_ms(th.core, batches, repeat, n)),
        "head": (per_frame_ms(cv.head, cv_persons, repeat, len(cv_persons)),
                 per_frame_ms(th.head, th_single, repeat, n),
                 per_frame_ms(th.head, th_batch, repeat, n)),
    }
    rows["total"] = tuple(a + b for a, b in zip(rows["core"], rows["head"], strict=True))
    w, h = size
    out = [f"### {w}x{h}: {len(frames)} frames, best of {repeat}",
           "",
           f"background model from 150 frames: OpenCV {1e3 * cv_bg:.1f} ms, "
           f"torch {1e3 * th_bg:.1f} ms",
           "",
           "| stage | OpenCV ms/frame | torch 1 frame | torch batch 32 | ratio 1 frame | "
           "ratio batch |",
           "|---|---|---|---|---|---|"]
    for name, (c, t1, tb) in rows.items():
        out.append(f"| {name} | {c:.3f} | {t1:.3f} | {tb:.3f} | {t1 / c:.2f} | {tb / c:.2f} |")
    c, _, tb = rows["total"]
    out += ["", f"whole video: OpenCV {1e3 / c:.0f} fps, torch in batches {1e3 / tb:.0f} fps", ""]
    return out


def bench_kornia(data: Path, repeat: int) -> list[str]:
    """kornia's operators for the stages where it has one, beside the tracker's (160x120)."""
    import kornia
    from kornia.contrib import connected_components

    from snhc.tracker.regions import BLOCK_FILL, block_counts, block_size, label_blocks

    reference, frames = load_frames(data, 32, (160, 120))
    th = TorchTracker(reference)
    b = block_size(160)
    out = ["### kornia (160x120, ms per frame)", "",
           "| operation | batch | tracker | kornia |", "|---|---|---|---|"]
    for n in (1, 32):
        x = torch.from_numpy(frames[:n])
        on = block_counts(foreground(x, th.lo, th.hi), b) >= round(BLOCK_FILL * b * b)
        onf = on.float().unsqueeze(1)
        ours = per_frame_ms(label_blocks, [on], repeat, n)
        theirs = per_frame_ms(lambda g: connected_components(g, num_iterations=120), [onf],
                              repeat, n)
        out.append(f"| block-grid components (kornia: 120 iterations) | {n} | {ours:.3f} | "
                   f"{theirs:.3f} |")
        bgr = x.permute(0, 3, 1, 2).float() / 255
        gray = per_frame_ms(kornia.color.bgr_to_grayscale, [bgr], repeat, n)
        out.append(f"| colour conversion (not a stage of the method) | {n} | - | {gray:.3f} |")
    return out + [""]


def main() -> int:
    ap = argparse.ArgumentParser(description="tracker speed: torch vs OpenCV")
    ap.add_argument("--data", type=Path, default=REPO.parent / "shared" / "data")
    ap.add_argument("--frames", type=int, default=128)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--kornia", action="store_true", help="also time kornia's operators")
    args = ap.parse_args()
    torch.set_num_threads(1)
    cv2.setNumThreads(1)
    print(f"torch {torch.__version__}, OpenCV {cv2.__version__}, one thread each\n")
    with torch.inference_mode():  # as in Tracker.process
        for size in ((160, 120), (640, 480)):
            print("\n".join(bench(args.data, size, args.frames, args.repeat)))
        if args.kornia:
            print("\n".join(bench_kornia(args.data, args.repeat)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
