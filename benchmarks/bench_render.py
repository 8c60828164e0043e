"""Headless renderer figures: fps at 640x480 for Nancy and the default avatar, the cost of
skinning (the same mesh drawn skinned and unskinned in the same run), shadows, and crowds.

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_render.py [--seconds 1.5] [--crowd 100]

Palettes come from EPFL's applause.bap through engine.pose (computed before timing), so the
vertices move as they do in the player. Each frame is render + read_rgb (which waits for the
GPU), as in `snhc render`. llvmpipe's thread count is LP_NUM_THREADS (default: all cores).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from snhc.content.model import Body
from snhc.engine.render import Camera, Renderer, headless_context

REPO = Path(__file__).resolve().parent.parent

SHARED = Path(os.environ.get("SNHC_SHARED_DATA", REPO.parent / "shared" / "data"))
NANCY = SHARED / "vrml" / "nancy_3name3d_v1.2b.wrl"
APPLAUSE = SHARED / "bap" / "epfl_1998" / "applause.bap"
SIZE = (640, 480)


def load_bodies() -> dict[str, Body]:
    bodies = {}
    try:
        from snhc.content.convert import convert

        bodies["nancy"] = convert(NANCY).body
    except Exception as exc:  # the converter or the data is missing
        print(f"# nancy skipped: {exc}")
    try:
        from snhc.content.pack import DEFAULT_PACK, load_pack

        bodies["default avatar"] = load_pack(DEFAULT_PACK)
    except Exception as exc:
        print(f"# default avatar skipped: {exc}")
    return bodies


def animated_palettes(body: Body, frames: int, characters: int) -> np.ndarray:
    """(frames, characters, J, 4, 4): applause.bap, each character at its own phase."""
    try:
        from snhc.content.bap import read_bap
        from snhc.engine.pose import ClipBinding, JointGraph, forward_kinematics, skinning_matrices

        graph = JointGraph.from_body(body)
        binding = ClipBinding(read_bap(APPLAUSE), graph)
        out = []
        for f in range(frames):
            t = f / 25.0 + np.arange(characters) * 0.37
            out.append(skinning_matrices(graph, forward_kinematics(graph, binding.sample(
                t, loop=True))))
        return np.stack(out).astype(np.float32)
    except Exception as exc:
        print(f"# rest-pose palettes ({exc})")
        return np.tile(np.eye(4, dtype=np.float32), (frames, characters, len(body.joints), 1, 1))


def spread(palettes: np.ndarray, spacing: float) -> np.ndarray:
    """Place the characters of each frame on a square grid on the floor."""
    n = palettes.shape[1]
    side = int(np.ceil(np.sqrt(n)))
    grid = np.stack([np.arange(n) % side, np.zeros(n), np.arange(n) // side], axis=1)
    offsets = (grid - [(side - 1) / 2, 0, (side - 1) / 2]) * spacing
    place = np.tile(np.eye(4, dtype=np.float32), (n, 1, 1))
    place[:, :3, 3] = offsets
    return np.einsum("nik,fnjkl->fnjil", place, palettes).astype(np.float32), offsets


def time_frames(renderer: Renderer, items_per_frame, camera: Camera, seconds: float,
                skinning: bool = True) -> tuple[float, float, int]:
    """Mean wall and process-CPU ms per frame (render + read_rgb) over at least `seconds`.

    CPU time covers llvmpipe's threads too: on a shared machine it is steadier than wall time.
    """
    for items in items_per_frame[:3]:  # warm-up: shader compile, first uploads
        renderer.render(items, camera, skinning=skinning)
        renderer.read_rgb()
    n, start, cpu = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - start < seconds or n < 5:
        renderer.render(items_per_frame[n % len(items_per_frame)], camera, skinning=skinning)
        renderer.read_rgb()
        n += 1
    wall = (time.perf_counter() - start) / n * 1000
    return wall, (time.process_time() - cpu) / n * 1000, n


def row(label: str, timing: tuple[float, float, int], extra: str = "") -> None:
    wall, cpu, n = timing
    print(f"{label:<46} {wall:8.2f} ms {1000 / wall:7.1f} fps | CPU {cpu:8.2f} ms/frame"
          f"  ({n} frames){extra}")


def bench_body(ctx, name: str, body: Body, seconds: float) -> None:
    verts = sum(len(s.positions) for s in body.segments)
    tris = sum(len(s.triangles) for s in body.segments)
    print(f"\n## {name}: {len(body.joints)} joints, {verts} vertices, {tris} triangles")
    palettes = animated_palettes(body, 60, 1)
    cam = Camera.preset("three-quarter", body.bounds(), SIZE[0] / SIZE[1])
    results = {}
    for shadows in (True, False):
        renderer = Renderer(ctx, SIZE, shadows=shadows)
        mesh = renderer.add_body(body)
        frames = [[(mesh, p)] for p in palettes]
        for skinning in (True, False):
            if skinning is False and shadows:
                continue  # unskinned draws no shadow: compare like with like below
            timing = time_frames(renderer, frames, cam, seconds, skinning)
            results[(shadows, skinning)] = timing
            row(f"{name}: {'skinned' if skinning else 'unskinned'}, "
                f"shadow {'on' if shadows else 'off'}", timing)
        renderer.release()
    (w1, c1, _), (w0, c0, _) = results[(False, True)], results[(False, False)]
    print(f"{name}: skinned / unskinned (no shadow): wall {w1 / w0:.2f}, CPU {c1 / c0:.2f}")


def bench_crowd(ctx, name: str, body: Body, count: int, seconds: float) -> None:
    print(f"\n## crowd: {count} x {name}, one instanced draw")
    palettes, offsets = spread(animated_palettes(body, 20, count), spacing=0.9 / body.fit_scale())
    lo, hi = body.bounds()
    bounds = [lo + offsets.min(axis=0), hi + offsets.max(axis=0)]
    cam = Camera.preset("three-quarter", bounds, SIZE[0] / SIZE[1])
    for shadows in (False, True):
        renderer = Renderer(ctx, SIZE, shadows=shadows)
        mesh = renderer.add_body(body)
        frames = [[(mesh, p)] for p in palettes]
        row(f"crowd {count}: shadow {'on' if shadows else 'off'}",
            time_frames(renderer, frames, cam, seconds), f"  draw calls {renderer.draw_calls}")
        renderer.release()
    # The same crowd as `count` separate draw calls (what instancing saves)
    renderer = Renderer(ctx, SIZE, shadows=False)
    meshes = [renderer.add_body(body)] * count
    frames = [[(m, p[i:i + 1]) for i, m in enumerate(meshes)] for p in palettes]
    row(f"crowd {count}: one draw per character, shadow off",
        time_frames(renderer, frames, cam, seconds), f"  draw calls {renderer.draw_calls}")
    renderer.release()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.5, help="timing per figure")
    parser.add_argument("--crowd", type=int, default=100, help="characters in the crowd")
    args = parser.parse_args()
    ctx = headless_context()
    print(f"# {ctx.info['GL_RENDERER']} | GL {ctx.version_code} | {SIZE[0]}x{SIZE[1]} | "
          f"LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'default')} | "
          f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')} | "
          f"{os.cpu_count()} CPUs")
    bodies = load_bodies()
    for name, body in bodies.items():
        bench_body(ctx, name, body, args.seconds)
    if bodies:
        name = "default avatar" if "default avatar" in bodies else next(iter(bodies))
        bench_crowd(ctx, name, bodies[name], args.crowd, args.seconds)


if __name__ == "__main__":
    main()
