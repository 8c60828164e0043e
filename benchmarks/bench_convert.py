"""Convert time per real model: parse and extract, best of N runs, and MB/s.

    .venv/bin/python benchmarks/bench_convert.py [--runs 3] [--data ../shared/data]

Prints one line per model under shared/data/vrml and shared/data/x3d: the file size on disk,
the size of its (decompressed) text, counts, parse / extract / total milliseconds, and the
text MB per second of the whole conversion; then how many files converted.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

from snhc.content.convert import Conversion, convert  # noqa: E402
from snhc.content.errors import SnhcError  # noqa: E402
from snhc.content.vrml.loader import read_text  # noqa: E402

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
        f"{'model':<50} {'KiB':>6} {'text KiB':>8} {'joints':>6} {'segs':>5} {'verts':>7} "
        f"{'tris':>7} {'parse ms':>9} {'extract ms':>10} {'total ms':>9} {'MB/s':>6}"
    )
    total, done = 0.0, 0
    for path in models:
        name = str(path.relative_to(args.data))
        text_bytes = len(read_text(path, 1 << 30)[0].encode("utf-8"))
        try:
            elapsed, conv = min((_timed(path) for _ in range(args.runs)), key=lambda r: r[0])
        except SnhcError as exc:
            print(f"{name:<50} FAIL {exc}")
            continue
        total += elapsed
        done += 1
        s = conv.stats
        print(
            f"{name:<50} {path.stat().st_size / 1024:6.0f} {text_bytes / 1024:8.0f} "
            f"{s['joints']:6d} {s['segments']:5d} {s['vertices']:7d} {s['triangles']:7d} "
            f"{s['parse_s'] * 1e3:9.1f} {s['extract_s'] * 1e3:10.1f} {elapsed * 1e3:9.1f} "
            f"{text_bytes / elapsed / 1e6:6.2f}"
        )
    print(f"{done}/{len(models)} models converted, {total:.2f} s in all (best of {args.runs} each)")


def _timed(path: Path) -> tuple[float, Conversion]:
    start = time.perf_counter()
    conv = convert(path)
    return time.perf_counter() - start, conv


if __name__ == "__main__":
    main()
