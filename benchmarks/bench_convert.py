"""Convert time per real model: parse and extract, best of N runs.

    .venv/bin/python benchmarks/bench_convert.py [--runs 3] [--data ../shared/data]

Prints one line per model under shared/data/vrml and shared/data/x3d.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

from content.convert import convert  # noqa: E402

DEFAULT_DATA = Path(__file__).resolve().parents[2] / "shared" / "data"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument(
        "--data", type=Path, default=Path(os.environ.get("SNHC_SHARED_DATA", DEFAULT_DATA))
    )
    args = ap.parse_args()
    models = sorted(
        p
        for sub in ("vrml", "x3d")
        for p in (args.data / sub).rglob("*")
        if p.suffix in (".wrl", ".x3d")
    )
    print(
        f"{'model':<50} {'KiB':>6} {'joints':>6} {'segs':>5} {'verts':>7} {'tris':>7} "
        f"{'parse ms':>9} {'extract ms':>10} {'total ms':>9}"
    )
    total = 0.0
    for path in models:
        best = None
        for _ in range(args.runs):
            start = time.perf_counter()
            conv = convert(path)
            elapsed = time.perf_counter() - start
            if best is None or elapsed < best[0]:
                best = (elapsed, conv)
        elapsed, conv = best
        total += elapsed
        s = conv.stats
        print(
            f"{str(path.relative_to(args.data)):<50} {path.stat().st_size / 1024:6.0f} "
            f"{s['joints']:6d} {s['segments']:5d} {s['vertices']:7d} {s['triangles']:7d} "
            f"{s['parse_s'] * 1e3:9.1f} {s['extract_s'] * 1e3:10.1f} {elapsed * 1e3:9.1f}"
        )
    print(f"{len(models)} models, {total:.2f} s in all (best of {args.runs} each)")


if __name__ == "__main__":
    main()
