"""Parse and convert time and MB/s on every real model, beside PyVRML97 on the same files.

    .venv/bin/python benchmarks/bench_vrml.py [--repeat 7] [--no-pyvrml97]

Columns: content.vrml parsing (`parse_file`), the whole conversion to a Body
(`content.convert.convert`: parse + H-Anim extraction), and PyVRML97 parsing.

PyVRML97 (the VRML97 parser on PyPI) is not a project dependency; install it only for this
comparison:  .venv/bin/pip install PyVRML97==2.3.1   (without it, its column says so).

MB/s counts the decompressed text. content.vrml is timed through `parse_file` (reading and
gunzipping included); PyVRML97 is handed the text already in memory, and runs in a child
process per file so that its failures (it overflows the stack on nested PROTO instances)
cannot disturb this one. Times are the best of --repeat runs, as CPU time of the parsing
process (the figures then stay meaningful on a loaded machine); wall time is shown too.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DATA = REPO.parent / "shared" / "data"
PYVRML97_TIMEOUT_S = 120


def model_files() -> list[Path]:
    return sorted(p for d in ("vrml", "x3d") for p in (DATA / d).rglob("*")
                  if p.suffix in (".wrl", ".x3d"))


def best_of(fn, repeat: int) -> tuple[float, float]:
    """(best CPU seconds, best wall seconds) of `repeat` calls."""
    cpu = wall = float("inf")
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        fn()
        cpu = min(cpu, time.process_time() - c0)
        wall = min(wall, time.perf_counter() - w0)
    return cpu, wall


def ours(path: Path, repeat: int) -> dict:
    from snhc.content.errors import ParseError
    from snhc.content.vrml import parse_file

    try:
        scene = parse_file(path)
    except ParseError as exc:
        return {"ok": False, "error": str(exc)}
    cpu, wall = best_of(lambda: parse_file(path), repeat)
    return {"ok": True, "cpu": cpu, "wall": wall, "nodes": sum(1 for _ in scene.walk()),
            "warnings": len(scene.diagnostics)}


def converted(path: Path, repeat: int) -> dict:
    from snhc.content.convert import convert
    from snhc.content.errors import SnhcError

    try:
        convert(path)
    except SnhcError as exc:
        return {"ok": False, "error": str(exc)}
    cpu, wall = best_of(lambda: convert(path), repeat)
    return {"ok": True, "cpu": cpu, "wall": wall}


def pyvrml97_worker(path: str, repeat: int) -> None:
    """Child process: time PyVRML97 on one file and print a JSON line."""
    from snhc.content.vrml.loader import read_text

    sys.setrecursionlimit(20000)  # give it every chance: its default limit fails sooner
    try:
        from vrml.vrml97 import parser
    except ImportError:
        print(json.dumps({"ok": False, "error": "not installed"}))
        return
    text, _ = read_text(Path(path), 1 << 30)
    vrml_parser = parser.buildParser()
    try:
        success, _, end = vrml_parser.parse(text)
        if not success or end != len(text):
            raise ValueError(f"stopped at character {end} of {len(text)}")
    except Exception as exc:  # any failure of the foreign parser is a data point
        print(json.dumps({"ok": False, "error": f"{type(exc).__name__}: {exc}"[:120]}))
        return
    cpu, wall = best_of(lambda: vrml_parser.parse(text), repeat)
    print(json.dumps({"ok": True, "cpu": cpu, "wall": wall}))


def theirs(path: Path, repeat: int) -> dict:
    if path.suffix == ".x3d":
        return {"ok": False, "error": "no X3D XML support"}
    cmd = [sys.executable, __file__, "--pyvrml97-worker", str(path), "--repeat", str(repeat)]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=PYVRML97_TIMEOUT_S,
                             cwd=REPO)
    except subprocess.TimeoutExpired:
        return {"ok": False, "error": f"timed out after {PYVRML97_TIMEOUT_S} s"}
    lines = out.stdout.strip().splitlines()
    if out.returncode != 0 or not lines:
        return {"ok": False, "error": f"crashed (exit {out.returncode})"}
    return json.loads(lines[-1])


def size_of(path: Path) -> int:
    from snhc.content.vrml.loader import read_text

    return len(read_text(path, 1 << 30)[0].encode("utf-8"))


def cell(result: dict, size: int) -> str:
    if not result["ok"]:
        return f"{'FAIL':>9} {'':>8}  {result['error'][:38]:38}"
    ms = result["cpu"] * 1000
    return f"{ms:7.1f}ms {size / result['cpu'] / 1e6:6.2f}MB/s (wall {result['wall'] * 1000:.1f}ms)"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--no-pyvrml97", action="store_true", help="skip the PyVRML97 column")
    ap.add_argument("--pyvrml97-worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.pyvrml97_worker:
        pyvrml97_worker(args.pyvrml97_worker, args.repeat)
        return 0
    files = model_files()
    if not files:
        print(f"no models under {DATA}")
        return 1
    try:
        import vrml.vrml97.parser  # noqa: F401

        have_theirs = not args.no_pyvrml97
    except ImportError:
        have_theirs = False
        print("PyVRML97 not installed: .venv/bin/pip install PyVRML97==2.3.1 to compare\n")
    print(f"{'model':48} {'KB':>6}  {'content.vrml parse (CPU time)':38}  "
          f"{'convert to a Body (CPU time)':38}  {'PyVRML97 2.3.1 parse':38}")
    passed = {"ours": 0, "converted": 0, "theirs": 0}
    for path in files:
        rel = path.relative_to(DATA).as_posix()
        size = size_of(path)
        mine = ours(path, args.repeat)
        body = converted(path, max(1, args.repeat // 2))
        other = theirs(path, max(1, args.repeat // 3)) if have_theirs else None
        passed["ours"] += mine["ok"]
        passed["converted"] += body["ok"]
        passed["theirs"] += bool(other and other["ok"])
        other_text = cell(other, size) if other else "(not run)"
        print(f"{rel:48} {size / 1024:6.1f}  {cell(mine, size):38}  {cell(body, size):38}  "
              f"{other_text}")
    print(f"\nfiles parsed: content.vrml {passed['ours']}/{len(files)}"
          + (f", PyVRML97 {passed['theirs']}/{len(files)}" if have_theirs else "")
          + f"; converted: {passed['converted']}/{len(files)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
