"""Headless renderer figures: fps at 640x480 for Nancy and the default avatar, the cost of
skinning (the same mesh drawn skinned and unskinned in the same run), shadows, crowds, and the
cost of base-colour textures (a textured avatar against the same mesh untextured, in turns).

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_render.py [--seconds 1.5]
        [--crowd 100,1000] [--file-frames 60] [--rounds 5] [--only-file] [--only-textures]
        [--only-crowd]

Palettes come from EPFL's applause.bap through engine.pose (computed before timing), so the
vertices move as they do in the player. Each frame is render + read_rgb (which waits for the
GPU). llvmpipe's thread count is LP_NUM_THREADS (default: all cores). The crowds are
`snhc render --crowd N`'s scene, drawn by the new path (levels of detail, culling, coarse
shadows) and by today's (every character at full detail), as one instanced draw per level and
as one draw per character, beside llvmpipe's floor measured in the same run (a plain mesh's
fixed cost, the cost of a skinned triangle) and issue 19's targets. Last, `snhc render`'s
whole loop to .gif, PNG frames and .mp4 with the synchronous readback it used to have against
the readback ring it has now (`engine.render.readback`), interleaved in the same run.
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
TEXTURED = ("Michelle.glb", "Godette_vrm_v4.vrm", "kaykit_manny/manny_med_mod.gltf")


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
                skinning: bool = True, least: int = 5) -> tuple[float, float, int]:
    """Mean wall and process-CPU ms per frame (render + read_rgb) over at least `seconds` and
    `least` frames.

    CPU time covers llvmpipe's threads too: on a shared machine it is steadier than wall time.
    """
    for items in items_per_frame[:3 if least >= 5 else 1]:  # warm-up: shaders, first uploads
        renderer.render(items, camera, skinning=skinning)
        renderer.read_rgb()
    n, start, cpu = 0, time.perf_counter(), time.process_time()
    while time.perf_counter() - start < seconds or n < least:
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


def crowd_scene(ctx, body: Body, count: int, frames: int):
    """`snhc render --crowd` 's scene (engine.crowd: demo.bap, looping from different phases,
    spread over the floor and framed as a crowd) and its palettes at `frames` frames, posed by
    the engine's own systems; the pose systems' mean ms a frame."""
    from snhc.engine.loop.headless import scene_engine
    from snhc.engine.scene import Skeleton
    from snhc.engine.sources.bapfile import BapFileSource

    demo = REPO / "content" / "default" / "demo.bap"
    engine = scene_engine(body, [(BapFileSource(demo), 0.0)], SIZE, "three-quarter", ctx=ctx,
                          crowd=count)
    systems = engine.world.systems
    engine.world.systems = systems[:2]  # animation and skeleton: the pose side alone
    palettes, took = [], 0.0
    for k in range(frames):
        start = time.process_time()
        engine.update(k / engine.fps)
        took += time.process_time() - start
        palettes.append(np.stack([s.palette for _, s in engine.world.query(Skeleton)]))
    pose_ms = took / frames * 1e3  # CPU time: the pose is numpy on this thread
    engine.world.systems = systems
    return engine, palettes, pose_ms


def bench_floor(ctx, body: Body, seconds: float) -> tuple[float, float]:
    """llvmpipe's floor in this run: the fixed cost of a 640x480 frame (floor, clears, read
    back) with a plain mesh (one unskinned quad), and the cost of a skinned triangle (the slope
    from that to 10 default avatars at full detail, shadow off). Returns (fixed, per triangle)
    CPU ms."""
    from snhc.content.model import Joint, Material, Segment

    quad = Body("quad", [Joint("HumanoidRoot", -1, np.zeros(3))], [Segment(
        "quad", 0, 0, np.array([[-0.1, 0, 0], [0.1, 0, 0], [0.1, 0.2, 0], [-0.1, 0.2, 0]],
                                np.float32),
        np.tile(np.array([0, 0, 1], np.float32), (4, 1)), np.array([[0, 1, 2], [0, 2, 3]],
                                                                   np.uint32),
        np.tile(np.array([0, 0, 1], np.float32), (2, 1)))], [Material()])
    print("\n## llvmpipe's floor (this run): a plain mesh, then skinned triangles")
    renderer = Renderer(ctx, SIZE, shadows=False, culling=False)
    plain = renderer.add_body(quad)
    cam = Camera.preset("three-quarter", body.bounds(), SIZE[0] / SIZE[1])
    fixed = time_frames(renderer, [[(plain, np.eye(4, dtype=np.float32)[None])]], cam, seconds,
                        skinning=False)
    row("plain mesh (2 triangles, unskinned): fixed cost", fixed)
    renderer.release()
    engine, palettes, _ = crowd_scene(ctx, body, 10, 10)
    renderer = engine.renderer
    renderer.lod = renderer.culling = renderer.shadows = False
    mesh = renderer.add_body(body)
    camera = engine.camera
    assert camera is not None
    skinned = time_frames(renderer, [[(mesh, p)] for p in palettes], camera, seconds)
    triangles = 10 * mesh.num_triangles
    per = (skinned[1] - fixed[1]) / triangles
    row(f"10 default avatars, full detail ({triangles} triangles)", skinned,
        f"  -> {per * 1e3:.3f} us CPU a skinned triangle")
    renderer.release()
    return fixed[1], per


CROWD_TARGETS = {100: 25.0, 1000: 10.0}  # fps, issue 19


def bench_crowd(ctx, body: Body, count: int, seconds: float, floor: tuple[float, float]) -> None:
    """The crowd of `snhc render --crowd`, drawn by the new path (levels of detail, culling,
    coarse shadows) and by today's (the full mesh for every character, no culling), each as one
    instanced draw per level and as one draw per character, in the same run. The new path's
    figures are the best of three turns of `seconds` / 3 (a shared machine's load comes and
    goes); today's take seconds a frame and are timed once, over a few frames."""
    print(f"\n## crowd: {count} x default avatar over the floor (snhc render --crowd {count}), "
          "shadow on")
    engine, palettes, pose_ms = crowd_scene(ctx, body, count, 12)
    renderer, camera = engine.renderer, engine.camera
    assert renderer is not None and camera is not None
    mesh = renderer.add_body(body)  # lod on (the crowd turned it on): with its levels
    print(f"levels: {[mesh.num_triangles] + [d.num_triangles for d in mesh.lods]} triangles")
    heavy = count * mesh.num_triangles > 2_000_000  # today's path: seconds a frame
    results, drawn = {}, {}
    for path in ("new", "today"):
        renderer.lod = renderer.culling = path == "new"
        for kind in ("instanced", "one draw per character"):
            frames = ([[(mesh, p)] for p in palettes] if kind == "instanced" else
                      [[(mesh, p[i:i + 1]) for i in range(len(p))] for p in palettes])
            if path == "new":  # the best of three turns (benchmarks/timing.py's rule)
                timing = min((time_frames(renderer, frames, camera, seconds / 3)
                              for _ in range(3)), key=lambda t: t[0])
            else:  # seconds a frame: a few frames, once
                timing = time_frames(renderer, frames, camera, 0, least=2 if heavy else 5)
            results[(path, kind)] = timing
            stats = drawn[(path, kind)] = renderer.stats
            row(f"crowd {count}, {path} path, {kind}", timing,
                f"  draws {renderer.draw_calls}, characters by level {stats.characters}, "
                f"{stats.triangles} + {stats.shadow_triangles} shadow triangles")
    print(f"crowd {count}: pose (animation + skeleton systems, batched) {pose_ms:.2f} ms CPU a "
          "frame")
    new_wall, new_cpu, _ = results[("new", "instanced")]
    old_wall, old_cpu, _ = results[("today", "instanced")]
    one_wall, one_cpu, _ = results[("new", "one draw per character")]
    fps = 1000 / (new_wall + pose_ms)
    target = CROWD_TARGETS.get(count)
    verdict = "" if target is None else (f"; target >= {target:g} fps: "
                                         f"{'met' if fps >= target else 'NOT met'}")
    print(f"crowd {count}: new path {fps:.1f} fps (pose + draw, wall){verdict}; today's "
          f"{1000 / (old_wall + pose_ms):.2f} fps; new / today: wall {new_wall / old_wall:.3f},"
          f" CPU {new_cpu / old_cpu:.3f}; instanced / one draw per character (new path): wall "
          f"{new_wall / one_wall:.2f}, CPU {new_cpu / one_cpu:.2f}")
    fixed, per = floor
    stats = drawn[("new", "instanced")]
    work = (stats.triangles + stats.shadow_triangles) * per
    print(f"crowd {count}: llvmpipe's floor for the new path's triangles: {fixed:.1f} ms fixed + "
          f"{work:.1f} ms = {fixed + work:.1f} ms CPU (measured: {new_cpu:.1f})")
    renderer.release()


def sync_render(engine, frames: range, out: Path, kind: str) -> None:
    """The render-to-file path before the readback ring: each frame drawn, then read back
    synchronously (`read_rgb` waits for the GPU), then encoded, one after the other."""
    from snhc.engine.video import open_writer

    with open_writer(out, engine.fps, engine.renderer.size, kind) as writer:
        for k in frames:
            writer.write(engine.render_frame(k), frame=k)


def bench_render_to_file(ctx, body: Body, frames: int, rounds: int) -> None:
    """`snhc render`'s whole loop (scene update, draw, read back, encode) at 640x480 to each
    output kind, the synchronous readback against the ring (engine.loop.headless, depth 3),
    interleaved in the same run; best of `rounds`."""
    import tempfile

    from snhc.engine.loop.headless import render_frames, scene_engine
    from snhc.engine.sources.bapfile import BapFileSource

    demo = REPO / "content" / "default" / "demo.bap"
    engine = scene_engine(body, [(BapFileSource(demo), 0.0)], SIZE, "front", ctx=ctx)
    span = range(min(frames, engine.frames or frames))
    print(f"\n## render to file: {len(span)} frames of demo.bap, {SIZE[0]}x{SIZE[1]}, "
          f"best of {rounds} (wall ms a frame, process CPU ms a frame)")
    with tempfile.TemporaryDirectory() as tmp:
        for kind, name in (("gif", "clip.gif"), ("png", "frames/"), ("mp4", "clip.mp4")):
            best: dict[str, tuple[float, float]] = {}
            for _ in range(rounds):
                for label in ("synchronous read_rgb", "ring of 3 + encoder thread"):
                    out = Path(tmp) / f"{label[:4]}-{name}"
                    start, cpu = time.perf_counter(), time.process_time()
                    if label.startswith("sync"):
                        sync_render(engine, span, out, kind)
                    else:
                        render_frames(engine, span, out, kind, quiet=True)
                    took = ((time.perf_counter() - start) / len(span) * 1e3,
                            (time.process_time() - cpu) / len(span) * 1e3)
                    best[label] = min(best.get(label, took), took)
            (w0, c0), (w1, c1) = best["synchronous read_rgb"], best["ring of 3 + encoder thread"]
            for label, (w, c) in best.items():
                print(f"{kind:<4} {label:<28} {w:8.2f} ms {1000 / w:6.1f} fps | CPU {c:7.2f} ms")
            print(f"{kind:<4} ring / synchronous: wall {w1 / w0:.2f}, CPU {c1 / c0:.2f}")
    engine.renderer.release()


def untextured(body: Body) -> Body:
    """The same mesh with plain VRML-style materials: the colour as it is, no texture, drawn by
    the renderer's untextured path (the one VRML bodies take, pixel for pixel as before)."""
    from dataclasses import replace

    materials = [replace(m, texture=None, linear=False, alpha_mode="OPAQUE")
                 for m in body.materials]
    return replace(body, materials=materials)


def bench_textures(ctx, seconds: float, rounds: int) -> None:
    """Each textured avatar against itself untextured, in alternating turns (shadow on)."""
    from snhc.content.gltf import load_avatar

    print("\n## base-colour textures: textured / untextured, same mesh, alternating turns")
    for name in TEXTURED:
        try:
            body = load_avatar(SHARED / "avatars" / name).body
        except Exception as exc:
            print(f"# {name} skipped: {exc}")
            continue
        tris = sum(len(s.triangles) for s in body.segments)
        palettes = animated_palettes(body, 30, 1)
        cam = Camera.preset("front", body.bounds(), SIZE[0] / SIZE[1])
        renderer = Renderer(ctx, SIZE)
        meshes = {"textured": renderer.add_body(body), "untextured":
                  renderer.add_body(untextured(body))}
        walls: dict[str, list[float]] = {k: [] for k in meshes}
        cpus: dict[str, list[float]] = {k: [] for k in meshes}
        for _ in range(rounds):
            for kind, mesh in meshes.items():
                wall, cpu, _ = time_frames(renderer, [[(mesh, p)] for p in palettes], cam,
                                           seconds / rounds)
                walls[kind].append(wall)
                cpus[kind].append(cpu)
        ratio = [a / b for a, b in zip(walls["textured"], walls["untextured"], strict=True)]
        cpu_ratio = [a / b for a, b in zip(cpus["textured"], cpus["untextured"], strict=True)]
        print(f"{name} ({tris} triangles, {len(meshes['textured'].textures)} textures, "
              f"{len(meshes['textured'].ranges)} draws): textured "
              f"{np.median(walls['textured']):.2f} ms, untextured "
              f"{np.median(walls['untextured']):.2f} ms; ratio median {np.median(ratio):.3f} "
              f"(rounds {', '.join(f'{r:.2f}' for r in ratio)}), CPU ratio "
              f"{np.median(cpu_ratio):.3f}; target <= 1.10")
        renderer.release()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.5, help="timing per figure")
    parser.add_argument("--crowd", default="100,1000",
                        help="crowd sizes, comma-separated (default 100,1000; 0: none)")
    parser.add_argument("--file-frames", type=int, default=60,
                        help="frames rendered to each file kind (0: skip that figure)")
    parser.add_argument("--rounds", type=int, default=5,
                        help="best of this many interleaved runs (render to file; textured / "
                             "untextured turns)")
    parser.add_argument("--only-file", action="store_true",
                        help="only the render-to-file figure")
    parser.add_argument("--only-textures", action="store_true",
                        help="only the textured / untextured comparison")
    parser.add_argument("--only-crowd", action="store_true",
                        help="only llvmpipe's floor and the crowds")
    args = parser.parse_args()
    ctx = headless_context()
    print(f"# {ctx.info['GL_RENDERER']} | GL {ctx.version_code} | {SIZE[0]}x{SIZE[1]} | "
          f"LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'default')} | "
          f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')} | "
          f"{os.cpu_count()} CPUs")
    if args.only_textures:
        bench_textures(ctx, args.seconds * 2, args.rounds)
        return
    bodies = load_bodies()
    crowds = [int(n) for n in args.crowd.split(",") if int(n) > 0]
    if not args.only_file:
        if not args.only_crowd:
            for name, body in bodies.items():
                bench_body(ctx, name, body, args.seconds)
        if crowds and "default avatar" in bodies:
            avatar = bodies["default avatar"]
            floor = bench_floor(ctx, avatar, args.seconds)
            for count in crowds:
                bench_crowd(ctx, avatar, count, args.seconds, floor)
        if args.only_crowd:
            return
        bench_textures(ctx, args.seconds * 2, args.rounds)
    if args.file_frames and "default avatar" in bodies:
        bench_render_to_file(ctx, bodies["default avatar"], args.file_frames, args.rounds)


if __name__ == "__main__":
    main()
