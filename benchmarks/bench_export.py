"""Export time per frame: a .bap clip to glTF (.glb) and to BVH, on Nancy and the built-in avatar.

    .venv/bin/python benchmarks/bench_export.py [--repeat 40] [--runs 3]

The clip is applause.bap from ../shared/data (59 frames) tiled `--repeat` times, so the fixed
cost (building the joint graph, the mesh) is spread over a long clip; the short clip alone is
timed too. Best of `--runs`; the body is loaded once, outside the timing.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
from timing import best

import snhc
from snhc.content.bap import BapClip

DATA = Path(os.environ.get("SNHC_SHARED_DATA", Path(__file__).resolve().parents[2] / "shared"
                           / "data"))


def tiled(clip: BapClip, repeat: int) -> BapClip:
    return replace(clip, values=np.tile(clip.values, (repeat, 1)),
                   masks=np.tile(clip.masks, (repeat, 1)),
                   frame_numbers=np.arange(clip.num_frames * repeat))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=40, help="tile applause this many times")
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    clip = snhc.read_bap(DATA / "bap" / "epfl_1998" / "applause.bap")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        bodies = {"Nancy": snhc.load_body(DATA / "vrml" / "nancy_3name3d_v1.2b.wrl"),
                  "avatar": snhc.load_body(None)}
    print("format  body    joints  frames   total ms   per frame    file")
    with tempfile.TemporaryDirectory() as tmp:
        for name, body in bodies.items():
            for frames in (clip, tiled(clip, args.repeat)):
                for kind, export in (("glb", snhc.export_gltf), ("bvh", snhc.export_bvh)):
                    out = Path(tmp) / f"bench.{kind}"
                    seconds = best(lambda export=export, frames=frames, body=body, out=out:
                                   export(frames, body, out), args.runs)
                    print(f"{kind:<7} {name:<7} {len(body.joints):6d} {frames.num_frames:7d} "
                          f"{seconds * 1e3:10.1f} {seconds / frames.num_frames * 1e6:8.1f} µs "
                          f"{out.stat().st_size / 1e6:6.2f} MB")


if __name__ == "__main__":
    main()
