"""Pose-layer cost, the batched path against today's in the same run, and the arithmetic floor.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_pose.py [--repeat 30] [--against REV]

1. Per body (the H-Anim default skeleton, 89 joints; Nancy, 17) and for 1 and 1,000 characters
   playing ../shared/data/bap/epfl_1998/applause.bap at spread times: sample + FK + skin and
   BAP values → pose + FK + skin, today's path (ClipBinding.sample / pose_from_values →
   forward_kinematics → skinning_matrices, the code the engine ran before the batched path)
   beside the batched one (PoseBatch), with issue 19's targets: 1,000 × 89 joints ≤ 5 ms,
   1,000 × Nancy ≤ 1 ms, one character no slower than today. Also the batched path with every
   joint computed (no joint left out because the clip never turns it): the worst case.
2. The floor: one numpy 4×4 matmul over all 89,000 joints, one components-first 3×4 product
   over them (the FK's arithmetic, as its einsum does it per level), and writing the
   (1000, 89, 4, 4) float32 palettes.
3. The engine's animation + skeleton systems for 1 and 1,000 characters placed on a grid: this
   tree against the tree of commit REV (default: the last commit before the batched path),
   each in a fresh process, REV's extracted by `git archive` into a temporary folder.

Times are this process's CPU time (time.process_time: numpy on one thread, so the work done,
whatever else the shared machine runs), the best of --repeat runs after one warm-up run.
Bodies come from ../shared/data/spec/hanim_joints.csv.
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Callable
from io import BytesIO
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
from snhc.engine.pose.batch import PoseBatch  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DATA = Path(os.environ.get("SNHC_SHARED_DATA", REPO.parent / "shared" / "data"))
BEFORE = "6682e35"  # the last commit before the batched pose path
TARGET_MS = {("hanim", 1000): 5.0, ("nancy", 1000): 1.0}  # issue 19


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


# The systems, timed in a fresh process on either tree (argv: tree or '', data, kind, count).
SYSTEMS = r"""
import csv, math, sys, time
if sys.argv[1]:
    sys.path.insert(0, sys.argv[1])
import numpy as np
import snhc
assert not sys.argv[1] or snhc.__file__.startswith(sys.argv[1]), snhc.__file__
from snhc.content.model import Body, Joint
from snhc.engine.engine import Engine
from snhc.engine.scene import Placement
from snhc.engine.sources.bapfile import BapFileSource
data, kind, count, frames = sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
rows = [r for r in csv.DictReader(open(data + "/spec/hanim_joints.csv")) if r["type"] == "joint"]
if kind == "nancy":
    rows = [r for r in rows if r["in_nancy"] == "yes"]
    entries = [(r["name"], r["nancy_parent"], r["nancy_center_m"]) for r in rows]
else:
    entries = [(r["name"], r["parent"], r["default_center_m"]) for r in rows]
index = {n: i for i, (n, _, _) in enumerate(entries)}
body = Body(kind, [Joint(n, index[p] if p else -1, np.array(c.split(), dtype=float))
                   for n, p, c in entries], [], [])
engine = Engine()
source = BapFileSource(data + "/bap/epfl_1998/applause.bap")
side = math.ceil(math.sqrt(count))
for i in range(count):
    engine.add_character(body, source, start=(i % 30) / 30.0, loop=True,
                         placement=Placement.at(x=(i % side) * 0.8, z=-(i // side) * 0.8))
engine.update(0.0)
spent = []
for k in range(frames):
    t0 = time.process_time()
    engine.update(k / 30.0 + 0.013)  # between BAP frames: interpolation included
    spent.append(time.process_time() - t0)
print(min(spent) * 1e3)
"""


def old_tree(rev: str, into: Path) -> Path:
    """Commit `rev`'s package laid out as `import snhc` finds it: snhc/ with its part folders
    inside (older commits map them in setup.py, newer ones link them from snhc/)."""
    archive = subprocess.run(["git", "archive", rev, "snhc", "content", "engine"], cwd=REPO,
                             capture_output=True, check=True).stdout
    with tarfile.open(fileobj=BytesIO(archive)) as tar:
        tar.extractall(into / "src", filter="data")
    package = into / "tree" / "snhc"
    package.mkdir(parents=True)
    for f in (into / "src" / "snhc").iterdir():
        f.rename(package / f.name)
    for part in ("content", "engine"):
        if (package / part).is_symlink():
            (package / part).unlink()
        (into / "src" / part).rename(package / part)
    return into / "tree"


def systems_ms(tree: str, kind: str, count: int, frames: int) -> float:
    out = subprocess.run([sys.executable, "-c", SYSTEMS, tree, str(DATA), kind, str(count),
                          str(frames)], capture_output=True, text=True, check=True, cwd=REPO)
    return float(out.stdout.split()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=30)
    parser.add_argument("--against", default=BEFORE, help=f"commit for section 3 ({BEFORE})")
    parser.add_argument("--frames", type=int, default=20, help="frames timed in section 3")
    args = parser.parse_args()
    clip = read_bap(DATA / "bap" / "epfl_1998" / "applause.bap")
    print(f"numpy {np.__version__}, OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']}, "
          f"clip {clip.name} ({clip.num_frames} frames @ {clip.fps:g} fps), CPU ms, best of "
          f"{args.repeat}; load average {os.getloadavg()[0]:.1f}")

    def ms(fn: Callable[[], object]) -> float:
        return best(fn, args.repeat, warm_up=True, clock=time.process_time) * 1e3

    for kind in ("hanim", "nancy"):
        graph = JointGraph.from_body(body(kind))
        binding = ClipBinding(clip, graph)
        binding.rotations  # noqa: B018 (pose every frame once: both paths read them cached)
        plan = graph.plan(binding.turning)
        print(f"\n{kind}: {len(graph.names)} joints in {len(graph.levels)} levels; applause "
              f"turns {int(binding.turning.sum())}: the batch computes {plan.size} in "
              f"{len(plan.levels) + 1} levels")
        for count in (1, 1000):
            times = np.linspace(0.0, binding.duration, count, endpoint=False) + 0.013
            si = clip.si_values()[np.arange(count) % clip.num_frames]  # a frame each
            today = ms(lambda t=times, g=graph, b=binding: skinning_matrices(
                g, forward_kinematics(g, b.sample(t, loop=True))))
            today_v = ms(lambda v=si, g=graph: skinning_matrices(
                g, forward_kinematics(g, pose_from_values(g, v))))
            batch = PoseBatch(graph, count, binding.turning)
            new = ms(lambda b=batch, t=times, c=binding: (b.sample([(c, t, True)]), b.solve()))
            values = PoseBatch(graph, count, graph.turning(np.any(si != 0, axis=0)))
            new_v = ms(lambda b=values, v=si: (b.set_values(v), b.solve()))
            target = TARGET_MS.get((kind, count))
            if target:  # the whole frame's pose, by either path (issue 19: values included)
                said = [f"{path} {'met' if t <= target else 'NOT met'}"
                        for path, t in (("sample", new), ("values", new_v))]
                goal = f"target <= {target:g} ms: {', '.join(said)}"
            else:
                met = new <= today and new_v <= today_v
                goal = f"target not slower than today: {'met' if met else 'NOT met'}"
            print(f"  {count:5d} characters: sample+FK+skin {today:7.3f} ms today -> {new:7.3f} "
                  f"ms batched ({today / new:5.1f}x) | values->pose+FK+skin {today_v:7.3f} -> "
                  f"{new_v:7.3f} ms ({today_v / new_v:5.1f}x) | {goal}")
            if count > 1:
                dense = PoseBatch(graph, count, np.ones(len(graph.names), dtype=bool))
                all_j = ms(lambda b=dense, t=times, c=binding: (b.sample([(c, t, True)]),
                                                                 b.solve()))
                solve = ms(batch.solve)
                print(f"               of which solve (local, FK, palettes) {solve:.3f} ms; "
                      f"every joint computed ({dense.plan.size} in {len(dense.plan.levels) + 1}"
                      f" levels): sample+FK+skin {all_j:.3f} ms")

    print("\nfloor, 1,000 x 89 joints:")
    a, b, c = (np.random.rand(89_000, 4, 4) for _ in range(3))
    print(f"  one np.matmul of (89000, 4, 4) stacks: {ms(lambda: np.matmul(a, b, out=c)):.3f} ms")
    sa, sb, so = (np.random.rand(3, 4, 89_000) for _ in range(3))

    def affine() -> None:  # the FK step over every joint at once, components first, as FK
        np.einsum("rkn,kcn->rcn", sa[:, :3], sb, out=so)  # does it level by level
        so[:, 3] += sa[:, 3]
    palettes = np.random.rand(1000, 89, 4, 4).astype(np.float32)
    copy = np.empty_like(palettes)
    print(f"  one components-first 3x4 product over 89,000 joints: {ms(affine):.3f} ms")
    print(f"  writing the (1000, 89, 4, 4) float32 palettes (a copy): "
          f"{ms(lambda: np.copyto(copy, palettes)):.3f} ms")

    print(f"\nengine systems (animation + skeleton), applause, characters on a grid, CPU ms a "
          f"frame, best of {args.frames}, each in a fresh process: this tree against "
          f"{args.against}")
    with tempfile.TemporaryDirectory() as tmp_dir:
        tree = str(old_tree(args.against, Path(tmp_dir)))
        for kind in ("hanim", "nancy"):
            for count in (1, 1000):
                before = systems_ms(tree, kind, count, args.frames)
                now = systems_ms("", kind, count, args.frames)
                print(f"  {kind:5s} {count:5d} characters: {before:8.3f} ms at {args.against} "
                      f"-> {now:7.3f} ms now ({before / now:5.1f}x)")
    print(f"\nload average at the end {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
