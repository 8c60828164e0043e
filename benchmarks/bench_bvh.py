"""BVH import speed: frames per second of `.bvh -> BAP` (parse, the file's FK, retarget onto the
body, decompose into BAPs), for the shared mocap files on Nancy and the built-in avatar.

    .venv/bin/python benchmarks/bench_bvh.py [--runs 3] [--repeat 8]

Each file is timed as it is and with its motion tiled `--repeat` times (a long take: the fixed
cost, the joint graph and the per-joint numpy calls, spread over more frames). Best of
`--runs`; bodies are loaded once, outside the timing. Parsing the text is timed on its own,
and for 6 MB motion sections (cmu_walk tiled, and one-value rows) against the reader's own
line-by-line parser (`_motion_rows`, which it keeps for files that need it) in the same run.
"""

from __future__ import annotations

import argparse
import os
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
from timing import best

import snhc
from snhc.engine.bvh.reader import _motion_rows, parse_bvh
from snhc.engine.bvh.retarget import retarget

DATA = Path(os.environ.get("SNHC_SHARED_DATA", Path(__file__).resolve().parents[2] / "shared"
                           / "data"))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--repeat", type=int, default=8)
    args = parser.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bodies = {"avatar": snhc.load_body(None),
                  "nancy": snhc.load_body(DATA / "vrml" / "nancy_3name3d_v1.2b.wrl")}
    print(f"{'file':10} {'body':7} {'frames':>7} {'parse':>10} {'import':>10} {'frames/s':>9}")
    for name in ("cmu_walk", "karate"):
        text = (DATA / "bvh" / f"{name}.bvh").read_text()
        bvh = parse_bvh(text, name)
        parse = best(lambda text=text, name=name: parse_bvh(text, name), args.runs)
        long = replace(bvh, motion=np.tile(bvh.motion, (args.repeat, 1)))
        for body_name, body in bodies.items():
            for take in (bvh, long):
                spent = best(lambda take=take, body=body: retarget(take, body), args.runs)
                frames = take.num_frames
                print(f"{name:10} {body_name:7} {frames:7d} {parse * 1e3:8.1f}ms "
                      f"{spent * 1e3:8.1f}ms {frames / spent:9.0f}")
    print(f"\n{'6 MB motion':22} {'bytes':>10} {'frames':>9} {'parse':>9} {'by line':>9} "
          f"{'ratio':>6}")
    for label, text in _six_megabytes():
        bvh = parse_bvh(text, label)
        parse = best(lambda text=text, label=label: parse_bvh(text, label), args.runs)
        rows = text.split("Frame Time:", 1)[1].split("\n")[1:]
        columns = bvh.motion.shape[1]
        by_line = best(lambda rows=rows, c=columns, n=label: _motion_rows(rows, 0, c, n),
                       args.runs)
        print(f"{label:22} {len(text):10,d} {bvh.num_frames:9,d} {parse:8.2f}s {by_line:8.2f}s "
              f"{by_line / parse:5.1f}x")


def _six_megabytes() -> list[tuple[str, str]]:
    """cmu_walk's motion tiled to 6 MB, and 6 MB of one-value rows (a root with one channel)."""
    head, _, motion = (DATA / "bvh" / "cmu_walk.bvh").read_text().partition("MOTION")
    rows = motion.strip().splitlines()[2:]
    block = "\n".join(rows) + "\n"
    times = 6_000_000 // len(block) + 1
    walk = (head + f"MOTION\nFrames: {len(rows) * times}\nFrame Time: 0.00833333\n"
            + block * times)
    one = ("HIERARCHY\nROOT hip\n{\n OFFSET 0 0 0\n CHANNELS 1 Zrotation\n}\nMOTION\n"
           "Frames: 1500000\nFrame Time: 0.01\n" + "1.5\n" * 1_500_000)
    return [("cmu_walk tiled", walk), ("one-value rows", one)]


if __name__ == "__main__":
    main()
