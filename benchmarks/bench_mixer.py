"""Layered animation's cost in the engine: a crowd on mixers beside the same crowd on one clip.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_mixer.py [--repeat 20]

The engine's animation + skeleton systems (`Engine(None)`: no renderer), for 1 and 1,000
characters of the built-in avatar (89 joints) placed on a grid, each at its own start time:

- `clip`: applause.bap alone (the batched clip path: `PoseBatch.sample`);
- `idle + live head`: the idle under a live head (`layered(idle, LiveSource)`, the live view);
- `crossfade`: applause crossfading into sad (`sequence([applause, sad], 0.5, loop=True)`),
  the characters spread over the cycle, so some are in the fade at every frame;
- `3 layers`: applause on a layer at half weight over the idle, the live head on top.

Times are this process's CPU time (numpy on one thread: the work done, whatever else the shared
machine runs), per frame, the best of --repeat frames after a warm-up; the batch's computed
joints are printed beside them (the plan is the union of what the layers turn).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from snhc.content.load import load_body  # noqa: E402
from snhc.engine.engine import Engine  # noqa: E402
from snhc.engine.mixer import Mixer, layered, sequence  # noqa: E402
from snhc.engine.scene import Placement, Skeleton  # noqa: E402
from snhc.engine.sources import open_source  # noqa: E402
from snhc.engine.sources.live import LiveSource  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DATA = Path(os.environ.get("SNHC_SHARED_DATA", REPO.parent / "shared" / "data"))
IDLE = REPO / "content" / "default" / "idle.bap"


def live_head() -> LiveSource:
    head = LiveSource(fps=30.0, name="head", channels=np.isin(np.arange(296), [47, 48, 49]))
    values, mask = np.zeros(296, dtype=np.int64), np.zeros(296, dtype=bool)
    values[47:50], mask[47:50] = (5000, -12000, 3000), True
    head.push(0, values, mask)
    return head


def sources() -> dict[str, object]:
    applause = open_source(DATA / "bap" / "epfl_1998" / "applause.bap")
    sad = open_source(DATA / "bap" / "epfl_1998" / "sad.bap")
    three = Mixer("three")
    three.layer("idle").play(open_source(IDLE), loop=True)
    three.layer("arms", weight=0.5).play(applause, loop=True)
    three.layer("head").play(live_head())
    return {"clip": applause, "idle + live head": layered(open_source(IDLE), live_head()),
            "crossfade": sequence([applause, sad], 0.5, loop=True), "3 layers": three}


def frame_ms(source, count: int, repeat: int) -> tuple[float, int]:
    body = load_body(None)
    engine = Engine()
    for i in range(count):
        engine.add_character(body, source, start=-0.037 * i, loop=True,
                             placement=Placement.at(x=float(i % 40), z=float(i // 40)))
    times = []
    for k in range(repeat + 1):
        t0 = time.process_time()
        engine.update(k / 30)
        times.append(time.process_time() - t0)
    entity = next(iter(engine.world.query(Skeleton)))[0]
    batch = engine.world.get(entity, Skeleton).batch
    return 1e3 * min(times[1:]), 0 if batch is None else batch.plan.size


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20)
    args = parser.parse_args()
    print(f"animation + skeleton systems, CPU ms a frame, best of {args.repeat}; the built-in "
          f"avatar (89 joints); load average {os.getloadavg()[0]:.1f}")
    print(f"{'source':<20}{'1 character':>14}{'1,000':>10}  joints computed")
    for name, source in sources().items():
        one, _ = frame_ms(source, 1, args.repeat)
        crowd, joints = frame_ms(source, 1000, args.repeat)
        print(f"{name:<20}{one:>14.2f}{crowd:>10.2f}  {joints}")
    print(f"load average after: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
