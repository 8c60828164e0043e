"""The face method's speed beside MediaPipe FaceMesh, on the same real frames, in one run.

  OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_face.py [--frames 128] [--repeat 3]
      [--rounds 1] [--video ../shared/data/video/headtrackr/capture4.mp4] [--size 320x240]
      [--mediapipe-python .venv-mediapipe/bin/python]

Prints milliseconds per frame, one thread each: the face method (tracker.face.FaceTracker) fed
one frame at a time (live) and in batches of 32 (offline), with its stages, and MediaPipe's
legacy FaceMesh (the reference CSVs' own model, video mode, one face). MediaPipe 0.10.21 needs
numpy<2 (and opencv-contrib-python), which cannot live beside snhc's pins, so it runs in its
own environment, made once by

  python3.11 -m venv .venv-mediapipe
  .venv-mediapipe/bin/pip install -r benchmarks/requirements-mediapipe.txt

and is given here with --mediapipe-python: this script writes the frames to a temporary .npy,
runs itself there as the worker (pinned to one CPU), and reads its timing back. Without it,
MediaPipe is tried in this interpreter and skipped with the reason when it cannot be imported.
Each figure is the best of --repeat runs over the same frames (the machine is shared); with
--rounds both peers are measured again in turn, each round's ratio against its own MediaPipe
figure. Both run pinned to the same CPU.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
VIDEO = REPO.parent / "shared" / "data" / "video" / "headtrackr" / "capture4.mp4"


def read_frames(video: Path, n: int, size: tuple[int, int]) -> list:
    from snhc.tracker.capture import VideoSource

    src = VideoSource(video, size)
    frames = src.read_batch(n)
    src.close()
    if len(frames) < n:
        raise SystemExit(f"{video}: only {len(frames)} frames, asked for {n}")
    return frames


def time_face(frames: list, batch: int, repeat: int) -> tuple[float, dict[str, float]]:
    """Best ms/frame over `repeat` runs of a fresh tracker (its first detection included),
    and that run's stages."""
    from snhc.tracker.face import FaceTracker
    from snhc.tracker.pipeline import TrackerConfig

    h, w = frames[0].image.shape[:2]
    best, stages = float("inf"), {}
    for _ in range(repeat):
        tracker = FaceTracker(TrackerConfig(size=(w, h)))
        t0 = time.perf_counter()
        for i in range(0, len(frames), batch):
            tracker.process(frames[i : i + batch])
        ms = 1e3 * (time.perf_counter() - t0) / len(frames)
        if ms < best:
            best, stages = ms, tracker.stage_ms()
    return best, stages


def mediapipe_ms(images: np.ndarray, repeat: int) -> float:
    """Best ms/frame of FaceMesh over the (N, H, W, 3) BGR images, here (one CPU)."""
    import cv2
    import mediapipe as mp

    _one_cpu()
    rgb = [cv2.cvtColor(im, cv2.COLOR_BGR2RGB) for im in images]
    best = float("inf")
    for _ in range(repeat):
        with mp.solutions.face_mesh.FaceMesh(static_image_mode=False, max_num_faces=1) as mesh:
            t0 = time.perf_counter()
            found = sum(mesh.process(im).multi_face_landmarks is not None for im in rgb)
            best = min(best, 1e3 * (time.perf_counter() - t0) / len(rgb))
    if found < len(rgb):
        print(f"mediapipe found a face in {found} of {len(rgb)} frames", file=sys.stderr)
    return best


def _one_cpu() -> None:
    """Pin this process to one CPU (the same one for both peers: a fairer pair on a shared
    machine than two that the scheduler moves about)."""
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})


def time_mediapipe(python: str | None, images: np.ndarray, repeat: int) -> tuple[float | None, str]:
    """MediaPipe's best ms/frame on the images (None when it cannot run) and a note."""
    if python:
        return mediapipe_elsewhere(python, images, repeat)
    try:
        import mediapipe
    except ImportError as exc:
        return None, f"not installed here ({exc}); see --mediapipe-python"
    return mediapipe_ms(images, repeat), f"mediapipe {mediapipe.__version__}"


def mediapipe_elsewhere(python: str, images: np.ndarray, repeat: int) -> tuple[float | None, str]:
    """Run the MediaPipe worker in another interpreter on the same frames."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "frames.npy"
        np.save(path, images)
        run = subprocess.run([python, __file__, "--mediapipe-worker", str(path),
                              "--repeat", str(repeat)], capture_output=True, text=True)
    if run.returncode != 0:
        tail = (run.stderr.strip().splitlines() or ["no output"])[-1]
        return None, f"the worker failed ({python}): {tail}"
    result = json.loads(run.stdout.strip().splitlines()[-1])
    return result["ms"], f"mediapipe {result['version']} in {python}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=128)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--rounds", type=int, default=1,
                    help="measure both peers this many times in turn (the machine's load moves)")
    ap.add_argument("--video", type=Path, default=VIDEO)
    ap.add_argument("--size", default="320x240")
    ap.add_argument("--mediapipe-python", help="an interpreter with mediapipe 0.10.21")
    ap.add_argument("--mediapipe-worker", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.mediapipe_worker:
        import mediapipe

        ms = mediapipe_ms(np.load(args.mediapipe_worker), args.repeat)
        print(json.dumps({"ms": ms, "version": mediapipe.__version__}))
        return 0
    import torch

    from snhc.tracker.capture import parse_size

    torch.set_num_threads(1)
    _one_cpu()
    frames = read_frames(args.video, args.frames, parse_size(args.size))
    images = np.stack([f.image for f in frames])
    print(f"{args.frames} frames of {args.video.name} at {args.size}, one thread on one CPU, "
          f"best of {args.repeat}, {args.rounds} round(s) in turn")
    print("| round | method | ms/frame | fps | / MediaPipe | stages (ms/frame) |\n"
          "|---|---|---|---|---|---|")
    for r in range(1, args.rounds + 1):
        rows = [(label, *time_face(frames, batch, args.repeat)) for label, batch in
                (("face method, 1 frame at a time", 1), ("face method, batch 32", 32))]
        ms_mp, note = time_mediapipe(args.mediapipe_python, images, args.repeat)
        for label, ms, stages in rows:
            parts = ", ".join(f"{k} {v:.2f}" for k, v in stages.items())
            ratio = f"{ms / ms_mp:.2f}" if ms_mp else ""
            print(f"| {r} | {label} | {ms:.2f} | {1e3 / ms:.0f} | {ratio} | {parts} |")
        if ms_mp is None:
            print(f"| {r} | MediaPipe FaceMesh | skipped: {note} | | | |")
        else:
            print(f"| {r} | MediaPipe FaceMesh ({note}) | {ms_mp:.2f} | {1e3 / ms_mp:.0f} | 1 | |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
