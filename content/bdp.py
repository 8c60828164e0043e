"""The BDP file: one Body as text, read back bit for bit (format: docs/bdp-format.md).

The paper's BDP file lists the number of segments, then per segment its name, vertex count,
triangle count, geometry and connectivity. This keeps that structure and adds what a player
needs: a versioned header, units, provenance, materials, joints (name, parent, centre), the
segment → joint binding, normals and optional skin weights.

Exactness: float32 arrays are written as the shortest decimal that reads back to the same
float32, float64 scalars (joint centres, material values, units) as Python's `repr`. The
writer re-reads every float block it formats and falls back to the float64 `repr` (exact by
construction) for any value that would not come back identical.

Speed: the numeric blocks are contiguous runs of lines whose length is known from the
header, so each block is one slice of the file's bytes parsed in one `np.fromstring` call;
only on an error are its lines examined one by one to report the bad line.
"""

from __future__ import annotations

import json
import math
import re
import warnings
from pathlib import Path

import numpy as np

from snhc.content.errors import ParseError, SnhcError
from snhc.content.model import Body, Joint, Material, Segment
from snhc.content.outputs import check_file, staged_files

MAGIC = "BDP"
VERSION = "1.0"

_TOKEN = re.compile(r'"(?:[^"\\]|\\.)*"|\S+')
_NONBLANK = re.compile(rb"\S")
# The longest record line (not a numeric block row): a header, a joint or a material is a few
# words, a provenance entry a paragraph; a 60 MB line would be millions of Python strings.
MAX_RECORD = 1 << 20
_SEGMENT_KEYS = (
    "segment",
    None,
    "joint",
    None,
    "material",
    None,
    "vertices",
    None,
    "triangles",
    None,
    "skin",
    None,
)  # keywords; None marks a value
_MATERIAL_FIELDS = 12  # name + diffuse 3 + specular 3 + emissive 3 + ambient, shininess, alpha


# --- writing ---------------------------------------------------------------------------------


def write_bdp(body: Body, path: str | Path) -> Path:
    """Write `body` to `path` as a BDP file (staged: an existing file is replaced only by a
    whole one, `snhc.content.outputs`); returns the path."""
    path = check_file(path, suffixes=(".bdp",), what="a BDP file")
    with staged_files(path) as (tmp,):
        tmp.write_text(dumps(body), encoding="utf-8", newline="\n")
    return path


def dumps(body: Body) -> str:
    """The BDP text of `body`."""
    out = [f"{MAGIC} {VERSION}", f"name {_q(body.name)}"]
    out.append(f"metres_per_unit {_f(body.metres_per_unit)}")
    out.append(f"provenance {len(body.provenance)}")
    out += [f"{_q(k)} {_q(v)}" for k, v in body.provenance.items()]
    out.append(f"materials {len(body.materials)}")
    out += [_material_line(m) for m in body.materials]
    out.append(f"joints {len(body.joints)}")
    for j in body.joints:
        c = " ".join(_f(v) for v in np.asarray(j.center, np.float64).reshape(3))
        out.append(f"{_q(j.name)} {int(j.parent)} {c} {_q(j.source_name)}")
    out.append(f"segments {len(body.segments)}")
    for s in body.segments:
        out += _segment_lines(s)
    out.append("end")
    return "\n".join(out) + "\n"


def _q(text: str) -> str:
    return json.dumps(str(text), ensure_ascii=False)


def _f(value: float) -> str:
    return repr(float(value))


def _material_line(m: Material) -> str:
    values = [*m.diffuse, *m.specular, *m.emissive]
    values += [m.ambient_intensity, m.shininess, m.transparency]
    return " ".join([_q(m.name), *(_f(v) for v in values)])


def _check_shapes(s: Segment) -> None:
    """A segment whose arrays disagree would write a file no reader accepts: refuse it here."""
    v, t = len(s.positions), len(s.triangles)
    want = {"positions": (v, 3), "normals": (v, 3), "triangles": (t, 3), "face_normals": (t, 3)}
    if s.skin_joints is not None or s.skin_weights is not None:
        want.update(skin_joints=(v, 4), skin_weights=(v, 4))
    for field, shape in want.items():
        values = getattr(s, field)
        got = np.shape(values)
        if got != shape:
            raise ValueError(f"segment {s.name!r}: {field} has shape {got}, expected {shape}")
        if not np.isfinite(np.asarray(values, np.float32)).all():  # no reader would accept it
            raise ValueError(f"segment {s.name!r}: {field} holds a value that is not finite")


def _segment_lines(s: Segment) -> list[str]:
    _check_shapes(s)
    skinned = s.skin_joints is not None
    v, t = len(s.positions), len(s.triangles)
    head = f"segment {_q(s.name)} joint {int(s.joint)} material {int(s.material)}"
    lines = [f"{head} vertices {v} triangles {t} skin {int(skinned)}"]
    lines += ["positions", *_float_rows(s.positions, 3)]
    lines += ["normals", *_float_rows(s.normals, 3)]
    lines += ["triangles", *_int_rows(s.triangles, 3)]
    lines += ["face_normals", *_float_rows(s.face_normals, 3)]
    if s.skin_joints is not None and s.skin_weights is not None:  # both, by _check_shapes
        lines += ["skin_joints", *_int_rows(s.skin_joints, 4)]
        lines += ["skin_weights", *_float_rows(s.skin_weights, 4)]
    return lines


def _float_rows(values: np.ndarray, cols: int) -> list[str]:
    flat = np.ascontiguousarray(values, dtype=np.float32).reshape(-1)
    words = [str(x) for x in flat]  # numpy's shortest round-trip form of each float32
    if len(flat):
        back = np.fromstring(" ".join(words), dtype=np.float32, sep=" ")
        for i in np.flatnonzero(back.view(np.uint32) != flat.view(np.uint32)):
            words[i] = repr(float(flat[i]))  # exact float64 of an exact float32
    return [" ".join(words[i : i + cols]) for i in range(0, len(words), cols)]


def _int_rows(values: np.ndarray, cols: int) -> list[str]:
    rows = np.asarray(values, dtype=np.int64).reshape(-1, cols).tolist()
    return [" ".join(map(str, r)) for r in rows]


# --- reading ---------------------------------------------------------------------------------


def read_bdp(path: str | Path) -> Body:
    """Read a BDP file; a malformed one raises ParseError with its file and line."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:  # unreadable, a folder, a device that refuses reads
        raise SnhcError(f"{path}: cannot read: {exc.strerror or exc}") from None
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise ParseError(f"not UTF-8 text ({exc.reason})", str(path), line) from exc
    return _Reader(_Lines(data), str(path)).body()


def loads(text: str, filename: str = "<string>") -> Body:
    """Parse BDP text into a Body."""
    return _Reader(_Lines(text.encode("utf-8")), filename).body()


class _Lines:
    """The lines of UTF-8 text, located once by their newlines: no object per line.

    Only the line ends are kept, four bytes a line when the file is under 4 GiB (a file of
    newlines must not cost a Python int, or even eight bytes, per line). A numeric block is
    then one slice of the original bytes, handed to numpy as it is.
    """

    def __init__(self, data: bytes) -> None:
        self.data = data
        index = np.uint32 if len(data) < 1 << 32 else np.int64
        ends = np.flatnonzero(np.frombuffer(data, np.uint8) == 10).astype(index)
        if data and not data.endswith(b"\n"):
            ends = np.append(ends, np.array([len(data)], index))
        self.ends = ends

    def __len__(self) -> int:
        return len(self.ends)

    def start(self, i: int) -> int:
        return int(self.ends[i - 1]) + 1 if i else 0

    def length(self, i: int) -> int:
        return int(self.ends[i]) - self.start(i)

    def __getitem__(self, i: int) -> str:
        return self.data[self.start(i) : int(self.ends[i])].decode("utf-8")

    def span(self, start: int, stop: int) -> bytes:
        """The bytes of lines start .. stop - 1 (stop > start)."""
        return self.data[self.start(start) : int(self.ends[stop - 1])]

    def skip_blank(self, i: int) -> int:
        """The first line at or after `i` that is not blank (len(self) if none): one search,
        not one step per blank line."""
        if i >= len(self):
            return i
        m = _NONBLANK.search(self.data, self.start(i))
        return len(self) if m is None else int(np.searchsorted(self.ends, m.start()))


def _rows_intact(span: bytes, cols: int) -> bool:
    """Every line of `span` holds `cols` words: the right total split unevenly over the rows
    (`1 2` then `3 4 5 6`) is a damaged file, not a block."""
    b = np.frombuffer(span, np.uint8)
    word = b > 32  # every byte but blanks, tabs and line ends (the block holds only numbers)
    word_starts = np.flatnonzero(word & ~np.r_[False, word[:-1]])
    line_ends = np.r_[np.flatnonzero(b == 10), len(b)]
    words_before = np.searchsorted(word_starts, line_ends)
    return bool((words_before == cols * np.arange(1, len(line_ends) + 1)).all())


class _Reader:
    def __init__(self, lines: _Lines, filename: str) -> None:
        self.lines = lines
        self.file = filename
        self.pos = 0  # index of the next unread line = 1-based number of the line just read
        self.block_start = 0  # index of the first line of the last numeric block

    def error(self, message: str, line: int | None = None) -> ParseError:
        return ParseError(message, self.file, self.pos if line is None else line)

    # records: one line of tokens; blank lines and '#' comments may sit between records

    def record(self, what: str) -> list[str]:
        while True:
            self.pos = self.lines.skip_blank(self.pos)
            if self.pos >= len(self.lines):
                break
            if self.lines.length(self.pos) > MAX_RECORD:  # a record is a line of a few words
                self.pos += 1
                raise self.error(f"line longer than {MAX_RECORD} bytes where {what} was expected")
            line = self.lines[self.pos].strip()
            self.pos += 1
            if line and not line.startswith("#"):
                return _TOKEN.findall(line)
        raise self.error(f"file ends where {what} was expected", len(self.lines))

    def keyword(self, word: str, nargs: int) -> list[str]:
        tokens = self.record(f"'{word}'")
        if tokens[0] != word or len(tokens) != nargs + 1:
            raise self.error(f"expected '{word}' with {nargs} value(s), found {' '.join(tokens)!r}")
        return tokens[1:]

    def count(self, word: str) -> int:
        return self.integer(self.keyword(word, 1)[0], f"{word} count", lo=0)

    def string(self, token: str) -> str:
        if not token.startswith('"'):
            raise self.error(f"expected a quoted string, found {token!r}")
        try:
            text = json.loads(token)
            text.encode("utf-8")  # JSON's "\ud800" escape decodes to a lone surrogate
        except json.JSONDecodeError as exc:
            raise self.error(f"bad string {token}: {exc.msg}") from exc
        except UnicodeEncodeError:
            raise self.error(f"bad string {token}: a lone surrogate is not text") from None
        return text

    def number(self, token: str, what: str) -> float:
        try:
            value = float(token)
        except ValueError:
            raise self.error(f"{what}: expected a number, found {token!r}") from None
        if not math.isfinite(value):
            raise self.error(f"{what}: not a finite number: {token!r}")
        return value

    def integer(self, token: str, what: str, lo: int = -(2**63), hi: int = 2**63) -> int:
        try:
            value = int(token)
        except ValueError:
            raise self.error(f"{what}: expected an integer, found {token!r}") from None
        if not lo <= value < hi:
            raise self.error(f"{what} {value} out of range [{lo}, {hi})")
        return value

    # the sections

    def body(self) -> Body:
        # the very first line (no comment before it; a UTF-8 byte order mark is tolerated)
        magic = self.lines[0].lstrip("\ufeff").split() if len(self.lines) else []
        self.pos = 1
        if len(magic) != 2 or magic[0] != MAGIC:
            raise self.error(f"not a BDP file: expected '{MAGIC} {VERSION}' on the first line")
        if magic[1].split(".")[0] != VERSION.split(".")[0]:
            raise self.error(f"BDP version {magic[1]} is not supported (this reader: {VERSION})")
        name = self.string(self.keyword("name", 1)[0])
        mpu = self.number(self.keyword("metres_per_unit", 1)[0], "metres_per_unit")
        provenance = {}
        for _ in range(self.count("provenance")):
            pair = self.record("a provenance entry")
            if len(pair) != 2:
                raise self.error('a provenance entry is "key" "value"')
            provenance[self.string(pair[0])] = self.string(pair[1])
        materials = [self.material() for _ in range(self.count("materials"))]
        joints = [self.joint(i) for i in range(self.count("joints"))]
        nseg = self.count("segments")
        segments = [self.segment(len(joints), len(materials)) for _ in range(nseg)]
        self.keyword("end", 0)
        while (pos := self.lines.skip_blank(self.pos)) < len(self.lines):
            self.pos = pos
            rest = self.lines[self.pos].strip()
            self.pos += 1
            if rest and not rest.startswith("#"):
                raise self.error("text after 'end'")
        return Body(name, joints, segments, materials, mpu, provenance)

    def material(self) -> Material:
        t = self.record("a material")
        if len(t) != _MATERIAL_FIELDS + 1:
            raise self.error(f"a material is a name and {_MATERIAL_FIELDS} numbers")
        v = [self.number(x, "material") for x in t[1:]]
        diffuse, specular, emissive = ((v[k], v[k + 1], v[k + 2]) for k in (0, 3, 6))
        return Material(self.string(t[0]), diffuse, specular, emissive, ambient_intensity=v[9],
                        shininess=v[10], transparency=v[11])

    def joint(self, index: int) -> Joint:
        t = self.record("a joint")
        if len(t) != 6:
            raise self.error('a joint is "name" parent cx cy cz "source_name"')
        parent = self.integer(t[1], "joint parent", lo=-1)
        if parent >= index:  # a parent comes before its child: no forward link, no cycle
            raise self.error(f"joint {t[0]} has parent {parent}, not a joint before it")
        center = np.array([self.number(x, "joint centre") for x in t[2:5]], dtype=np.float64)
        return Joint(self.string(t[0]), parent, center, self.string(t[5]))

    def segment(self, njoints: int, nmaterials: int) -> Segment:
        t = self.record("a segment")
        if len(t) != len(_SEGMENT_KEYS) or any(
            k and k != w for k, w in zip(_SEGMENT_KEYS, t, strict=True)
        ):
            raise self.error(
                'expected: segment "name" joint J material M vertices V triangles T skin 0|1'
            )
        name = self.string(t[1])
        joint = self.integer(t[3], "segment joint", 0, max(njoints, 1))
        material = self.integer(t[5], "segment material", 0, max(nmaterials, 1))
        nv = self.integer(t[7], "vertex count", 0)
        nt = self.integer(t[9], "triangle count", 0)
        skinned = self.integer(t[11], "skin flag", 0, 2) == 1
        positions = self.block("positions", nv, 3, np.float32)
        normals = self.block("normals", nv, 3, np.float32)
        triangles = self.block("triangles", nt, 3, np.int64)
        self.check_range(triangles, nv, "triangle corner")
        triangles = triangles.astype(np.uint32)
        face_normals = self.block("face_normals", nt, 3, np.float32)
        skin_joints = skin_weights = None
        if skinned:
            skin_joints = self.block("skin_joints", nv, 4, np.int64)
            self.check_range(skin_joints, njoints, "skin joint")
            skin_joints = skin_joints.astype(np.uint16)
            skin_weights = self.block("skin_weights", nv, 4, np.float32)
        return Segment(
            name,
            joint,
            material,
            positions,
            normals,
            triangles,
            face_normals,
            skin_joints,
            skin_weights,
        )

    def block(self, word: str, rows: int, cols: int, dtype: type) -> np.ndarray:
        """`word` on its own line, then `rows` lines of `cols` numbers, parsed in bulk."""
        self.keyword(word, 0)
        start, stop = self.pos, self.pos + rows
        if stop > len(self.lines):
            raise self.error(f"file ends inside the {word} block ({rows} lines)", len(self.lines))
        self.block_start, self.pos = start, stop
        if rows == 0:
            return np.zeros((0, cols), dtype)
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # fromstring warns (not raises) on a bad token
            try:
                span = self.lines.span(start, stop)
                flat: np.ndarray | None = np.fromstring(span, dtype=dtype, sep=" ")
            except (ValueError, DeprecationWarning):
                flat = None
        if flat is None or flat.size != rows * cols or not _rows_intact(span, cols):
            raise self.bad_line(word, start, stop, cols, dtype)
        flat = flat.reshape(rows, cols)
        if flat.dtype.kind == "f" and not np.isfinite(flat).all():
            line = start + int(np.flatnonzero(~np.isfinite(flat).all(axis=1))[0]) + 1
            raise self.error(f"{word}: not a finite number in {self.lines[line - 1]!r}", line)
        return flat

    def bad_line(self, word: str, start: int, stop: int, cols: int, dtype: type) -> ParseError:
        convert = int if np.dtype(dtype).kind == "i" else float
        for i in range(start, stop):
            tokens = self.lines[i].split()
            try:
                ok = len(tokens) == cols and all(convert(x) is not None for x in tokens)
            except ValueError:
                ok = False
            if not ok:
                kind = "integers" if convert is int else "numbers"
                return self.error(f"{word}: expected {cols} {kind}, found {self.lines[i]!r}", i + 1)
        return self.error(f"{word}: malformed block", start + 1)  # pragma: no cover

    def check_range(self, values: np.ndarray, limit: int, what: str) -> None:
        """Every value of the block just read lies in [0, limit)."""
        bad = np.flatnonzero(((values < 0) | (values >= limit)).any(axis=1))
        if len(bad):
            row = int(bad[0])
            line = self.block_start + row + 1
            raise self.error(f"{what} out of range [0, {limit}): {values[row].tolist()}", line)
