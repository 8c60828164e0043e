"""Engine benchmarks (printed, never asserted in tests).

  .venv/bin/python benchmarks/bench_engine.py [--body BODY] [--bap FILE] [--frames N]

Without --body/--bap: Nancy playing EPFL's applause.bap, then the built-in avatar playing the
project's demo.bap.

1. CPU ms per frame in the animation + skeleton systems for 1, 100 and 1000 characters playing
   one .bap on one body (batched: one sample and one FK call per frame), and for 100 characters
   each with its own source (unbatched sampling) for comparison.
2. A whole headless frame (systems + render + readback) at 640x480 for 1 and 100 characters.
3. Start-up to first frame: a fresh process that builds the engine and renders frame 0 headless,
   timed from before its first import; it also checks that torch was never imported.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

REPO = Path(__file__).resolve().parent.parent
DATA = Path(os.environ.get("SNHC_SHARED_DATA", REPO.parent / "shared" / "data"))
DEFAULT_BAP = DATA / "bap" / "epfl_1998" / "applause.bap"
DEFAULT_BODY = DATA / "vrml" / "nancy_3name3d_v1.2b.wrl"
DEMO_BAP = REPO / "content" / "default" / "demo.bap"

FIRST_FRAME = """
import time, sys
t0 = time.perf_counter()
from snhc.content.load import load_body
from snhc.engine.loop.headless import scene_engine
from snhc.engine.sources import open_source
body = load_body({body!r})
engine = scene_engine(body, [(open_source({bap!r}, body=body), 0.0)], (640, 480), "front")
rgb = engine.render_frame(0)
t1 = time.perf_counter()
assert rgb.std() > 0, "frame 0 is empty"
print(f"{{(t1 - t0) * 1000:.0f}} {{'torch' in sys.modules}}")
"""


def systems_ms(body, source_for, count: int, frames: int) -> float:
    """Mean process-CPU ms per frame for `count` characters (world.update without a renderer;
    numpy on one thread, so CPU time is the work done, whatever else the machine runs)."""
    from snhc.engine.engine import Engine

    engine = Engine()
    for i in range(count):
        engine.add_character(body, source_for(i), start=(i % 30) / 30.0, loop=True)
    engine.update(0.0)  # warm-up
    t0 = time.process_time()
    for k in range(frames):
        engine.update(k / 30.0 + 0.013)  # between BAP frames: interpolation included
    return (time.process_time() - t0) * 1000 / frames


def frame_ms(body, source, count: int, frames: int) -> float:
    """Mean ms per deterministic frame (render_frame: systems, draw, readback), headless."""
    from snhc.engine.engine import Engine
    from snhc.engine.render.context import headless_context, release_context
    from snhc.engine.render.renderer import Renderer
    from snhc.engine.scene import Placement

    ctx = headless_context((640, 480))
    renderer = Renderer(ctx, (640, 480))
    engine = Engine(renderer)
    side = int(count ** 0.5 + 0.999)
    width = float(body.bounds()[1, 0] - body.bounds()[0, 0]) * 1.5
    for i in range(count):
        engine.add_character(body, source, start=(i % 30) / 30.0, loop=True,
                             placement=Placement.at(x=(i % side) * width, z=-(i // side) * width))
    engine.frame_camera("three-quarter")
    engine.render_frame(0)  # warm-up: upload, shader compile
    t0 = time.perf_counter()
    for k in range(frames):
        engine.render_frame(k)
    ms = (time.perf_counter() - t0) * 1000 / frames
    renderer.release()
    release_context(ctx)
    return ms


def bench(body_spec: str | None, bap: str, frames: int) -> bool:
    """Print every figure for one body and clip; True if torch was imported on the way."""
    from snhc.content.bap import read_bap
    from snhc.content.load import load_body
    from snhc.engine.sources.bapfile import BapFileSource

    body = load_body(body_spec)
    clip = read_bap(bap)
    shared = BapFileSource(bap)
    print(f"\n## body {body.name}: {len(body.joints)} joints; clip {Path(bap).name}: "
          f"{len(clip.values)} frames at {clip.fps:g} fps; {frames} frames timed")
    print("animation + skeleton systems, CPU ms per frame:")
    for count in (1, 100, 1000):
        ms = systems_ms(body, lambda i: shared, count, frames)
        print(f"  {count:5d} characters, one shared clip : {ms:8.2f} ms  "
              f"({ms * 1000 / count:7.1f} us per character)")
    ms = systems_ms(body, lambda i: BapFileSource(clip=clip), 100, frames)
    print(f"    100 characters, own source each  : {ms:8.2f} ms  "
          f"({ms * 10:7.1f} us per character)")

    print("whole headless frame, 640x480 (systems + render + readback):")
    for count in (1, 100):
        ms = frame_ms(body, shared, count, max(frames // 3, 5))
        print(f"  {count:5d} characters: {ms:8.1f} ms  ({1000 / ms:5.1f} fps)")

    code = FIRST_FRAME.format(bap=bap, body=body_spec)
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=REPO, check=True)
    total = (time.perf_counter() - t0) * 1000
    inner, torch_loaded = out.stdout.split()
    name = Path(body_spec).name if body_spec else "the built-in pack"
    print(f"start-up to first frame (640x480, headless, {name}): {inner} ms after interpreter "
          f"start, {total:.0f} ms with it; torch imported: {torch_loaded}")
    return torch_loaded == "True"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--body", default=None, help="a pack, .wrl or .x3d (default: Nancy "
                        "with applause.bap, then the built-in avatar with demo.bap)")
    parser.add_argument("--bap", default=None, help="the clip (default: as above)")
    parser.add_argument("--frames", type=int, default=30)
    args = parser.parse_args()
    if args.body or args.bap:
        runs = [(args.body, args.bap or str(DEFAULT_BAP))]
    else:
        runs = [(str(DEFAULT_BODY), str(DEFAULT_BAP)), (None, str(DEMO_BAP))]
    torch_seen = [bench(body, bap, args.frames) for body, bap in runs]
    return 1 if any(torch_seen) else 0


if __name__ == "__main__":
    sys.exit(main())
