"""Triangulating convex polygons: in bulk (`convex_polygons` + `fans`) vs ear clipping each.

    .venv/bin/python benchmarks/bench_triangulate.py [--count 50000] [--clip 2000]

For regular polygons of 5, 6, 8, 32 and 256 corners (turned and moved at random): the bulk
time for --count of them (at most 2 million corners), the ear clipper's time per polygon over
--clip of them (what a file of them cost before, and what a concave one still costs), and the
budget units a concave polygon of that size is charged (`clip_units`).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from snhc.content.geometry import convex_polygons, fans, triangulate_polygon  # noqa: E402
from snhc.content.geometry.polygons import clip_units  # noqa: E402


def polygons(count: int, n: int, rng: np.random.Generator) -> np.ndarray:
    """(count, n, 3) regular n-gons in random planes and places."""
    ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
    flat = np.c_[np.cos(ang), np.sin(ang), np.zeros(n)]
    turns = np.linalg.qr(rng.normal(size=(count, 3, 3)))[0]
    return flat @ turns + rng.normal(size=(count, 1, 3)) * 10


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=50_000)
    ap.add_argument("--clip", type=int, default=2_000)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    print(f"{'corners':>7} {'count':>7} {'bulk s':>8} {'bulk us/poly':>12} {'clip us/poly':>12} "
          f"{'units/concave':>13}")
    for n in (5, 6, 8, 32, 256):
        count = min(args.count, 2_000_000 // n)
        pts = polygons(count, n, rng)
        t = time.perf_counter()
        convex = convex_polygons(pts.reshape(-1, 3), np.full(count, n))
        fans(np.full(int(convex.sum()), n))
        bulk = time.perf_counter() - t
        assert convex.all()
        t = time.perf_counter()
        for p in pts[: args.clip]:
            triangulate_polygon(p)
        clip = (time.perf_counter() - t) / args.clip
        print(f"{n:>7} {count:>7} {bulk:>8.3f} {bulk / count * 1e6:>12.2f} {clip * 1e6:>12.0f} "
              f"{clip_units(np.array([n])):>13,}")


if __name__ == "__main__":
    main()
