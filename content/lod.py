"""Levels of detail: coarser triangle lists over a body's own vertices, for far characters.

A level keeps every vertex of the body as it is (position, normal, skin weights, texture
coordinates) and lists fewer triangles over them, per segment: meshoptimizer's quadric edge
collapse (`meshopt_simplify`) merges vertices into neighbours that already exist, so a level is
an index list and nothing more, and skinning, materials and textures apply to it unchanged.
Pieces smaller than a level's error (a finger, an eye at a distance) are pruned away.

A level's `error` is the largest distance, in model units, that the simplifier reports the
level's surface strays from the full mesh. The renderer draws a character with the coarsest
level whose error covers less than a pixel or so on screen (docs/rendering.md).

Levels are made once per body: at pack time for content packs (the `body.lod` file beside
`body.bdp`, written and read here; format: docs/content-pack.md), and for model files and
avatars the first time a renderer draws them (`engine.render.lod.lods_of`, kept for as long
as the body lives).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from snhc.content.bdp import _Lines, _Reader  # the BDP reader's records and bulk blocks
from snhc.content.errors import ParseError, SnhcError
from snhc.content.model import Body, Lod

MAGIC = "LOD"
VERSION = "1.0"
# Each level's target error, as a share of the body's height: at 640x480 a figure that fills
# the image is ~440 px tall, so level 1 (0.2 %) is under a pixel once the figure is under
# ~250 px, the last (3 %) once it is under ~20 px.
LEVEL_ERRORS = (0.005, 0.012, 0.03, 0.045)
MIN_GAIN = 0.8  # a level is kept only if it has at most 80 % of the previous one's triangles


def make_lods(body: Body, errors: tuple[float, ...] = LEVEL_ERRORS) -> list[Lod]:
    """The levels of detail of `body`, finest first (none for a body too small to simplify)."""
    import meshoptimizer as mo

    lo, hi = body.bounds()
    height = float(hi[1] - lo[1]) or float(np.linalg.norm(hi - lo)) or 1.0
    options = mo.SIMPLIFY_ERROR_ABSOLUTE | mo.SIMPLIFY_PRUNE
    lods: list[Lod] = []
    last = sum(len(s.triangles) for s in body.segments)
    for share in errors:
        triangles, reached = [], 0.0
        for seg in body.segments:
            indices = np.ascontiguousarray(seg.triangles, dtype=np.uint32).reshape(-1)
            if len(indices) == 0:
                triangles.append(np.zeros((0, 3), np.uint32))
                continue
            out = np.empty_like(indices)
            error = np.zeros(1, np.float32)
            n = mo.simplify(out, indices, np.ascontiguousarray(seg.positions, np.float32),
                            target_index_count=0, target_error=share * height, options=options,
                            result_error=error)
            triangles.append(out[:n].reshape(-1, 3).copy())
            reached = max(reached, float(error[0]))
        count = sum(len(t) for t in triangles)
        if count <= MIN_GAIN * last:
            lods.append(Lod(reached, triangles))
            last = count
    return lods


def fits(body: Body, lods: list[Lod]) -> bool:
    """True if every level has a triangle list per segment, each inside its segment."""
    return all(
        len(lod.triangles) == len(body.segments)
        and all(len(t) == 0 or int(t.max()) < len(s.positions)
                for t, s in zip(lod.triangles, body.segments, strict=True))
        for lod in lods)


# --- the body.lod file -----------------------------------------------------------------------


def dumps_lods(body: Body, lods: list[Lod]) -> str:
    """The levels as `body.lod` text: each segment's vertex count (what they index), then per
    level its error and triangles as rows `segment a b c`."""
    lines = [f"{MAGIC} {VERSION}", f"segments {len(body.segments)}",
             "vertices " + " ".join(str(len(s.positions)) for s in body.segments),
             f"levels {len(lods)}"]
    for k, lod in enumerate(lods, 1):
        rows = [np.c_[np.full(len(t), i, np.int64), t.astype(np.int64)]
                for i, t in enumerate(lod.triangles) if len(t)]
        table = np.concatenate(rows) if rows else np.zeros((0, 4), np.int64)
        lines += [f"level {k} error {lod.error!r} triangles {len(table)}", "triangles"]
        lines += [" ".join(map(str, r)) for r in table.tolist()]
    lines.append("end")
    return "\n".join(lines) + "\n"


def loads_lods(data: bytes, body: Body, filename: str = "<string>") -> list[Lod]:
    """Parse `body.lod` bytes for `body`; a malformed file raises ParseError (file, line), one
    made for another body an SnhcError."""
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ParseError(f"not UTF-8 text ({exc.reason})", filename, line) from exc
    r = _Reader(_Lines(data), filename)
    magic = r.lines[0].split() if len(r.lines) else []
    r.pos = 1
    if len(magic) != 2 or magic[0] != MAGIC or magic[1].split(".")[0] != VERSION.split(".")[0]:
        raise r.error(f"not a levels-of-detail file: expected '{MAGIC} {VERSION}' first")
    nseg = r.count("segments")
    tokens = r.record("'vertices'")
    if tokens[0] != "vertices" or len(tokens) != nseg + 1:
        raise r.error(f"expected 'vertices' and {nseg} counts")
    vertices = [r.integer(t, "vertex count", 0) for t in tokens[1:]]
    mine = [len(s.positions) for s in body.segments]
    if vertices != mine:
        raise SnhcError(f"{filename}: made for another body ({nseg} segments of "
                        f"{sum(vertices)} vertices; the body has {len(mine)} of {sum(mine)})")
    lods = []
    for k in range(r.count("levels")):
        head = r.record("a level")
        if len(head) != 6 or head[0::2] != ["level", "error", "triangles"]:
            raise r.error("expected: level K error E triangles T")
        if r.integer(head[1], "level number") != k + 1:
            raise r.error(f"expected level {k + 1}")
        error = r.number(head[3], "level error")
        rows = r.block("triangles", r.integer(head[5], "triangle count", 0), 4, np.int64)
        segment = rows[:, 0]
        r.check_range(segment[:, None], nseg, "segment")
        if (np.diff(segment) < 0).any():
            line = r.block_start + int(np.flatnonzero(np.diff(segment) < 0)[0]) + 2
            raise r.error("rows must be in segment order", line)
        limit = np.asarray(vertices, np.int64)[segment]
        bad = np.flatnonzero(((rows[:, 1:] < 0) | (rows[:, 1:] >= limit[:, None])).any(axis=1))
        if len(bad):
            raise r.error(f"triangle corner out of its segment's range: {rows[bad[0]].tolist()}",
                          r.block_start + int(bad[0]) + 1)
        cuts = np.searchsorted(segment, np.arange(1, nseg))
        lods.append(Lod(error, [t[:, 1:].astype(np.uint32) for t in np.split(rows, cuts)]))
    r.keyword("end", 0)
    return lods


def write_lods(body: Body, lods: list[Lod], path: str | Path) -> Path:
    path = Path(path)
    path.write_text(dumps_lods(body, lods), encoding="utf-8", newline="\n")
    return path


def read_lods(path: str | Path, body: Body) -> list[Lod]:
    """The levels in the file `path` for `body` (checked against its segments)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise SnhcError(f"{path}: cannot read: {exc.strerror or exc}") from None
    return loads_lods(data, body, str(path))
