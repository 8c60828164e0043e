"""The face method's speed beside MediaPipe FaceMesh, on the same real frames, in one run.

  OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_face.py [--frames 128] [--repeat 3]
      [--rounds 1] [--video ../shared/data/video/people/openface_default.wmv] [--size 320x240]
      [--mediapipe-python ../venv-mediapipe/bin/python]

Prints milliseconds per frame, one thread each, one frame at a time (live), both from the same
decoded 640x480 frames (openface_default.wmv is a 640x480 webcam clip): the face method
(tracker.face.FaceTracker) with the scaling to its analysis size (`--size`: the long side;
what `VideoSource` does for it), with its stages, and MediaPipe's legacy FaceMesh (the
reference CSVs' own model, video mode, one face) with its colour conversion. MediaPipe
0.10.21 needs numpy<2 (and opencv-contrib-python), which cannot live beside snhc's pins, so it
runs in its own environment, made once outside the repository by

  python3.11 -m venv ../venv-mediapipe
  ../venv-mediapipe/bin/pip install -r benchmarks/requirements-mediapipe.txt

and is given here with --mediapipe-python: this script writes the frames to a temporary .npy,
runs itself there as the worker (pinned to one CPU), and reads its timing back. Without it,
MediaPipe is tried in this interpreter and skipped with the reason when it cannot be imported.
Each figure is the best of --repeat runs over the same frames (the machine is shared); with
--rounds both peers are measured again in turn, each round's ratio against its own MediaPipe
figure, and the last line compares the best round of each. Both run pinned to the same CPU.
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
VIDEO = REPO.parent / "shared" / "data" / "video" / "people" / "openface_default.wmv"


def read_frames(video: Path, n: int) -> list:
    """The first n frames as decoded (the input's own size): (index, t, BGR image)."""
    import cv2

    cap = cv2.VideoCapture(str(video))
    frames = []
    while len(frames) < n and (got := cap.read())[0]:
        frames.append((len(frames), cap.get(cv2.CAP_PROP_POS_MSEC) / 1e3, got[1]))
    cap.release()
    if len(frames) < n:
        raise SystemExit(f"{video}: only {len(frames)} frames, asked for {n}")
    return frames


def time_face(frames: list, size: tuple[int, int], repeat: int) -> tuple[float, dict[str, float]]:
    """Best ms/frame over `repeat` runs of a fresh tracker fed one frame at a time, each
    scaled to the analysis size first (its first detection included), and that run's stages
    ("scale" is the scaling)."""
    from snhc.tracker.capture import Frame, analysis_size, resize
    from snhc.tracker.face import FaceTracker
    from snhc.tracker.pipeline import TrackerConfig

    h, w = frames[0][2].shape[:2]
    size = analysis_size((w, h), size)
    best, stages = float("inf"), {}
    for _ in range(repeat):
        tracker = FaceTracker(TrackerConfig(size=size))
        scale = 0.0
        t0 = time.perf_counter()
        for index, t, image in frames:
            t1 = time.perf_counter()
            frame = Frame(index, t, resize(image, size))
            scale += time.perf_counter() - t1
            tracker.process([frame])
        ms = 1e3 * (time.perf_counter() - t0) / len(frames)
        if ms < best:
            best = ms
            stages = {"scale": 1e3 * scale / len(frames), **tracker.stage_ms()}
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
    ap.add_argument("--size", default="320x240", help="the analysis size (its long side)")
    ap.add_argument("--mediapipe-python", help="an interpreter with mediapipe 0.10.21")
    ap.add_argument("--mediapipe-worker", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.mediapipe_worker:
        import mediapipe

        ms = mediapipe_ms(np.load(args.mediapipe_worker), args.repeat)
        print(json.dumps({"ms": ms, "version": mediapipe.__version__}))
        return 0
    from snhc.tracker.capture import parse_size

    _one_cpu()
    frames = read_frames(args.video, args.frames)
    images = np.stack([image for _, _, image in frames])
    h, w = images.shape[1:3]
    print(f"{args.frames} frames of {args.video.name} ({w}x{h}), the face method at {args.size} "
          f"(long side), one frame at a time, one thread on one CPU, best of {args.repeat}, "
          f"{args.rounds} round(s) in turn")
    print("| round | method | ms/frame | fps | / MediaPipe | stages (ms/frame) |\n"
          "|---|---|---|---|---|---|")
    best: list[float] = []
    best_mp: list[float] = []
    for r in range(1, args.rounds + 1):
        ms, stages = time_face(frames, parse_size(args.size), args.repeat)
        ms_mp, note = time_mediapipe(args.mediapipe_python, images, args.repeat)
        best.append(ms)
        if ms_mp is not None:
            best_mp.append(ms_mp)
        parts = ", ".join(f"{k} {v:.2f}" for k, v in stages.items())
        ratio = f"{ms / ms_mp:.2f}" if ms_mp else ""
        print(f"| {r} | face method | {ms:.2f} | {1e3 / ms:.0f} | {ratio} | {parts} |")
        if ms_mp is None:
            print(f"| {r} | MediaPipe FaceMesh | skipped: {note} | | | |")
        else:
            print(f"| {r} | MediaPipe FaceMesh ({note}) | {ms_mp:.2f} | {1e3 / ms_mp:.0f} | 1 | |")
    if best_mp:  # the least disturbed figure of each peer (the machine is shared)
        print(f"best of the rounds: face method {min(best):.2f} ms, MediaPipe {min(best_mp):.2f} "
              f"ms: {min(best) / min(best_mp):.2f}x MediaPipe's time")
    return 0


if __name__ == "__main__":
    sys.exit(main())
