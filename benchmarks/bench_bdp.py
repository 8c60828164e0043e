"""Load and save times of BDP files and content packs.

    .venv/bin/python benchmarks/bench_bdp.py [--repeat 15] [--nancy PATH]

Measures the built-in default avatar and, when the file is there, Nancy converted at run time
from ../shared/data/vrml/nancy_3name3d_v1.2b.wrl into a temporary pack (third-party geometry
is never stored in the project). Prints the best and median of `--repeat` runs: the best is
what the code costs, the median what a busy machine gives.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from snhc.content.bdp import read_bdp, write_bdp
from snhc.content.model import Body
from snhc.content.pack import BODY_FILE, DEFAULT_PACK, load_pack, save_pack

NANCY = Path(__file__).resolve().parents[2] / "shared/data/vrml/nancy_3name3d_v1.2b.wrl"


def times_ms(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    runs = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        runs.append((time.perf_counter() - start) * 1e3)
    return min(runs), statistics.median(runs)


def report(label: str, body: Body, pack: Path, repeat: int) -> None:
    bdp = pack / BODY_FILE
    verts = sum(len(s.positions) for s in body.segments)
    tris = sum(len(s.triangles) for s in body.segments)
    print(f"{label}: {len(body.joints)} joints, {len(body.segments)} segments, "
          f"{verts} vertices, {tris} triangles, BDP {bdp.stat().st_size / 1024:.0f} KiB")
    for what, fn in [("read_bdp", lambda: read_bdp(bdp)), ("load_pack", lambda: load_pack(pack))]:
        best, median = times_ms(fn, repeat)
        print(f"  {what:10s} best {best:7.2f} ms   median {median:7.2f} ms")
    with tempfile.TemporaryDirectory() as tmp:
        best, median = times_ms(lambda: write_bdp(body, Path(tmp) / "x.bdp"), max(3, repeat // 5))
    print(f"  {'write_bdp':10s} best {best:7.2f} ms   median {median:7.2f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15)
    parser.add_argument("--nancy", type=Path, default=NANCY)
    args = parser.parse_args()

    report("default avatar", load_pack(DEFAULT_PACK), DEFAULT_PACK, args.repeat)
    if not args.nancy.is_file():
        print(f"Nancy: {args.nancy} not found, skipped")
        return
    from snhc.content.convert import convert

    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        body = convert(args.nancy).body
        convert_ms = (time.perf_counter() - start) * 1e3
        pack = save_pack(body, Path(tmp) / "nancy")
        report(f"Nancy (converted in {convert_ms:.0f} ms)", body, pack, args.repeat)


if __name__ == "__main__":
    main()
