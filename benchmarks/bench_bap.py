"""Throughput of the .bap reader (bulk and streaming) and writer on a large generated file.

    .venv/bin/python benchmarks/bench_bap.py [--frames 100000] [--nbaps 186|296]

The file is generated into a temporary folder: a plausible motion where 40 BAPs move every
frame (arms, spine, head, root), with the mask changing every 25 frames.
"""

from __future__ import annotations

import argparse
import logging
import tempfile
import time
from pathlib import Path

import numpy as np

from snhc.content.bap import BapWriter, iter_bap_frames, read_bap, write_bap


def generate(path: Path, frames: int, nbaps: int) -> None:
    rng = np.random.default_rng(1)
    moving = np.sort(rng.choice(np.r_[1:123, 181:187] - 1, size=40, replace=False))
    t = np.arange(frames)[:, None] / 25.0
    phase = rng.uniform(0, 2 * np.pi, 40)
    amp = rng.uniform(5_000, 60_000, 40)
    curves = np.rint(amp * np.sin(2 * np.pi * 0.3 * t + phase)).astype(np.int64)
    values = np.zeros(nbaps, dtype=np.int64)
    with BapWriter(path, "bench", 25, nbaps) as w:
        for f in range(frames):
            mask = np.zeros(nbaps, dtype=bool)
            some = moving if f % 25 else moving[::2]  # every 25th frame sends half
            mask[some] = True
            values[moving] = curves[f]
            w.write_frame(f, values, mask)


def timed(fn):
    start = time.perf_counter()
    result = fn()
    return result, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100_000)
    parser.add_argument("--nbaps", type=int, default=296, choices=(186, 296))
    args = parser.parse_args()
    logging.disable(logging.WARNING)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.bap"
        _, t_write = timed(lambda: generate(path, args.frames, args.nbaps))
        mb = path.stat().st_size / 1e6
        print(f"file: {args.frames} frames, {args.nbaps}-token masks, {mb:.1f} MB")
        print(f"BapWriter (flush per frame): {t_write:6.2f} s  {mb / t_write:7.1f} MB/s  "
              f"{args.frames / t_write:9.0f} frames/s")
        best = min(timed(lambda: read_bap(path))[1] for _ in range(3))
        print(f"read_bap (bulk numpy):       {best:6.2f} s  {mb / best:7.1f} MB/s  "
              f"{args.frames / best:9.0f} frames/s")
        with open(path, encoding="latin-1") as f:
            n, t_stream = timed(lambda: sum(1 for _ in iter_bap_frames(f)))
        assert n == args.frames
        print(f"iter_bap_frames (streaming): {t_stream:6.2f} s  {mb / t_stream:7.1f} MB/s  "
              f"{args.frames / t_stream:9.0f} frames/s")
        clip = read_bap(path)
        _, t_out = timed(lambda: write_bap(clip, Path(tmp) / "out.bap"))
        print(f"write_bap (whole clip):      {t_out:6.2f} s  {mb / t_out:7.1f} MB/s")


if __name__ == "__main__":
    main()
