"""Pose-layer cost: forward kinematics per character-frame (1 and 1,000 characters), the sampler,
BAP values -> pose, and binding a clip. Prints figures; asserts nothing.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_pose.py [--repeat 30]

Bodies: the H-Anim default skeleton (89 joints) and Nancy (17 joints), built from
../shared/data/spec/hanim_joints.csv; clip: ../shared/data/bap/epfl_1998/applause.bap.
"""

from __future__ import annotations

import argparse
import csv
import os
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from timing import best  # noqa: E402

from snhc.content.bap import read_bap  # noqa: E402
from snhc.content.model import Body, Joint  # noqa: E402
from snhc.engine.pose import (  # noqa: E402
    ClipBinding,
    JointGraph,
    forward_kinematics,
    pose_from_values,
    skinning_matrices,
)

DATA = Path(os.environ.get("SNHC_SHARED_DATA", Path(__file__).resolve().parents[2] / "shared" /
                           "data"))


def body(kind: str) -> Body:
    with open(DATA / "spec" / "hanim_joints.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["type"] == "joint"]
    if kind == "nancy":
        rows = [r for r in rows if r["in_nancy"] == "yes"]
        entries = [(r["name"], r["nancy_parent"], r["nancy_center_m"]) for r in rows]
    else:
        entries = [(r["name"], r["parent"], r["default_center_m"]) for r in rows]
    index = {name: i for i, (name, _, _) in enumerate(entries)}
    joints = [Joint(n, index[p] if p else -1, np.array(c.split(), dtype=float))
              for n, p, c in entries]
    return Body(kind, joints, [], [])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=30)
    args = parser.parse_args()
    clip = read_bap(DATA / "bap" / "epfl_1998" / "applause.bap")
    print(f"numpy {np.__version__}, OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}, "
          f"clip {clip.name} ({clip.num_frames} frames @ {clip.fps:g} fps), best of {args.repeat}")
    def timed(fn) -> float:  # best of --repeat calls after one warm-up call
        return best(fn, args.repeat, warm_up=True)

    for kind in ("hanim", "nancy"):
        graph = JointGraph.from_body(body(kind))
        joints = len(graph.names)
        t_bind = timed(lambda g=graph: ClipBinding(clip, g))
        binding = ClipBinding(clip, graph)
        print(f"\n{kind}: {joints} joints, {len(graph.levels)} depth levels, "
              f"{graph.slots.shape[1]} BAP slots per joint; bind clip {t_bind * 1e3:.2f} ms")
        for count in (1, 1000):
            times = np.linspace(0.0, binding.duration, count, endpoint=False)
            pose = binding.sample(times, loop=True)
            si = np.tile(clip.si_values()[20], (count, 1))
            t_fk = timed(lambda p=pose, g=graph: forward_kinematics(g, p))
            world = forward_kinematics(graph, pose)
            t_skin = timed(lambda w=world, g=graph: skinning_matrices(g, w))
            t_sample = timed(lambda b=binding, t=times: b.sample(t, loop=True))
            t_values = timed(lambda g=graph, v=si: pose_from_values(g, v))
            total = t_sample + t_fk + t_skin
            print(f"  {count:5d} characters: FK {t_fk * 1e3:8.3f} ms = {t_fk / count * 1e6:7.2f} "
                  f"us/char-frame | sample {t_sample * 1e3:7.3f} ms = "
                  f"{t_sample / count * 1e6:6.2f} us/char | values->pose "
                  f"{t_values * 1e3:7.3f} ms | skin {t_skin * 1e3:6.3f} ms | "
                  f"sample+FK+skin {total * 1e3:7.3f} ms")


if __name__ == "__main__":
    main()
