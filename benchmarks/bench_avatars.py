"""Avatar figures on the shared avatars (../shared/data/avatars):

1. reading a glTF: snhc's reader (json + numpy, every accessor decoded) against pygltflib
   (its parse, then the same numpy decoding), best of --runs, and `load_avatar` whole;
2. the rest-pose rule: re-posing the bind mesh at load time and skinning that (what snhc
   does: two linear blends) against skinning the bind mesh with W_t * K in one blend (the
   per-joint rest offset in the binding it was weighed against), vertex distances over the
   applause and sad frames (docs/avatars.md, "Why re-pose at load time").

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_avatars.py [--runs 5]
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import numpy as np
from timing import best

REPO = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("SNHC_SHARED_DATA", REPO.parent / "shared" / "data"))
AVATARS = ("Michelle.glb", "Godette_vrm_v4.vrm", "Casual.glb",
           "kaykit_manny/manny_med_mod.gltf", "CesiumMan.glb")
CLIPS = ("applause", "sad")


def read_ours(path: Path) -> int:
    from snhc.content.gltf import Document

    doc = Document(path)
    return sum(doc.accessor(i).size for i in range(len(doc.list("accessors"))))


def read_pygltflib(path: Path) -> int:
    import pygltflib

    gltf = pygltflib.GLTF2()
    gltf = gltf.load(str(path)) if path.suffix == ".gltf" else gltf.load_binary(str(path))
    blob = gltf.binary_blob() if path.suffix != ".gltf" else \
        (path.parent / str(gltf.buffers[0].uri)).read_bytes()
    types = {5126: np.float32, 5125: np.uint32, 5123: np.uint16, 5121: np.uint8,
             5122: np.int16, 5120: np.int8}
    widths = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
    total = 0
    for a in gltf.accessors:
        view = gltf.bufferViews[a.bufferView]
        dtype = np.dtype(types[a.componentType])
        width = widths[a.type]
        stride = view.byteStride or dtype.itemsize * width
        raw = np.frombuffer(blob, np.uint8, (a.count - 1) * stride + dtype.itemsize * width,
                            (view.byteOffset or 0) + (a.byteOffset or 0))
        rows = np.lib.stride_tricks.as_strided(raw, (a.count, dtype.itemsize * width),
                                               (stride, 1))
        total += np.ascontiguousarray(rows).view(dtype).size
    return total


def bench_reading(runs: int) -> None:
    from snhc.content.gltf import load_avatar

    print("## reading: snhc (json + numpy) against pygltflib, best of", runs)
    for name in AVATARS:
        path = SHARED / "avatars" / name
        ours = best(lambda p=path: read_ours(p), runs, warm_up=True)
        theirs = best(lambda p=path: read_pygltflib(p), runs, warm_up=True)
        whole = best(lambda p=path: load_avatar(p), runs, warm_up=True)
        print(f"{name:34s} snhc {ours * 1e3:7.2f} ms  pygltflib {theirs * 1e3:8.2f} ms  "
              f"ratio {theirs / ours:6.1f}x | load_avatar {whole * 1e3:7.1f} ms")


def bench_rest_pose() -> None:
    """Both ways of skinning over every third frame of each clip."""
    from snhc.content.bap import read_bap
    from snhc.content.gltf import load_avatar
    from snhc.content.gltf import repose as module
    from snhc.engine.pose import ClipBinding, JointGraph, forward_kinematics

    print("\n## rest pose: re-posed at load (A) against one blend with W_t * K (B)")
    seen: list[tuple[np.ndarray, np.ndarray, np.ndarray, module.Repose]] = []
    apply = module.Repose.apply

    def spy(self, points, joints, weights):  # keep each primitive's bind-pose inputs
        seen.append((points, joints, weights, self))
        return apply(self, points, joints, weights)

    def blend(m, points, joints, weights):
        b = np.einsum("vk,vkab->vab", weights, m[joints])
        return np.einsum("vab,vb->va", b[:, :3, :3], points) + b[:, :3, 3]

    module.Repose.apply = spy  # type: ignore[method-assign]
    try:
        for name in AVATARS:
            seen.clear()
            body = load_avatar(SHARED / "avatars" / name).body
            graph = JointGraph.from_body(body)
            distances = []
            for clip in CLIPS:
                binding = ClipBinding(read_bap(SHARED / "bap" / "epfl_1998" / f"{clip}.bap"),
                                      graph)
                world = forward_kinematics(graph, binding.sample(
                    np.arange(0, binding.num_frames, 3) / binding.fps))
                for points, joints, weights, rest in seen:
                    bound = apply(rest, points, joints, weights)
                    for w in world:
                        a = blend(w, bound, joints, weights)
                        b = blend(w @ rest.world, points, joints, weights)
                        distances.append(np.linalg.norm(a - b, axis=1))
            d = np.concatenate(distances) * 1e3
            print(f"{name:34s} A-B vertex distance: median {np.median(d):.2f} mm, 99th "
                  f"percentile {np.percentile(d, 99):5.1f} mm, max {d.max():5.1f} mm")
    finally:
        module.Repose.apply = apply  # type: ignore[method-assign]


def main() -> None:
    parser = argparse.ArgumentParser(description=str(__doc__).splitlines()[0])
    parser.add_argument("--runs", type=int, default=5, help="runs per reading figure")
    args = parser.parse_args()
    if not (SHARED / "avatars").is_dir():
        raise SystemExit(f"no avatars in {SHARED / 'avatars'} (set SNHC_SHARED_DATA)")
    bench_reading(args.runs)
    bench_rest_pose()


if __name__ == "__main__":
    main()
