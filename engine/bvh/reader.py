"""Read a BVH (Biovision Hierarchy) file: the skeleton, the motion, and the file's own FK.

What the reader accepts (docs/interchange.md, "BVH in"):

* each joint's own CHANNELS line: any subset and order of `X/Y/Zposition` and `X/Y/Zrotation`;
  rotations are degrees about the joint's parent-frame axes, the first listed is the outermost
  (R = R1·R2·R3 acting on column vectors);
* a root with or without position channels; position channels of any joint replace its OFFSET
  (most files give them only to the root, whose OFFSET is then zero or the same point);
* `End Site` blocks (kept as the joint's `end` offset), any units (offsets are kept as written),
  `Frame Time` in seconds (from FRAME_TIMES[0] to FRAME_TIMES[1]);
* numbers within ±MAX_VALUE (offsets, positions in file units, angles in degrees);
* a UTF-8 byte order mark, `\r\n` or `\r` line ends, any spaces or tabs in `Frames:` and
  `Frame Time:`.

Bounds (a small file must not ask for unbounded work): at most MAX_JOINTS joints (read with a
stack, so any depth up to that parses) and MAX_BYTES bytes (the import bounds the frames it
makes: `retarget.MAX_FRAMES`); a FIFO or a device is refused (`content.files.read_input`).
A joint name that holds a control character is kept with it escaped (`printable`), as reports
print it.

A malformed file raises ParseError with its line and column.
"""

from __future__ import annotations

import io
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from snhc.content.diagnostics import Diagnostic
from snhc.content.errors import ParseError
from snhc.content.files import read_input
from snhc.content.printable import printable

MAX_BYTES = 512 << 20  # a file: about 4 hours of 120 fps mocap on a 60-joint skeleton
MAX_JOINTS = 10_000
FRAME_TIMES = (1e-4, 100.0)  # seconds: 10,000 down to 0.01 frames per second
MAX_VALUE = 1e9  # an offset, a position or an angle: beyond it the FK's sums overflow

_CHANNELS = {f"{a}{kind}" for a in "XYZ" for kind in ("position", "rotation")}
_TOKEN = re.compile(r"\S+")
_MOTION = re.compile(r"^[^\S\n]*MOTION[^\S\n]*$", re.M | re.I)
_FRAMES = re.compile(r"\s*frames\s*:(.*)", re.I | re.S)
_FRAME_TIME = re.compile(r"\s*frame\s+time\s*:(.*)", re.I | re.S)


@dataclass
class BvhJoint:
    name: str
    parent: int  # index into Bvh.joints, -1 for the root
    offset: np.ndarray  # (3,) from the parent joint, file units
    channels: tuple[str, ...]  # as listed, e.g. ("Zrotation", "Xrotation", "Yrotation")
    first_channel: int  # column of the first channel in the motion rows
    end: np.ndarray | None = None  # (3,) End Site offset, if the joint has one

    def rotation_order(self) -> str:
        """The rotation axes, outermost first: "zxy" for Zrotation Xrotation Yrotation."""
        return "".join(c[0].lower() for c in self.channels if c.endswith("rotation"))


@dataclass
class Bvh:
    joints: list[BvhJoint]
    frame_time: float  # seconds
    motion: np.ndarray  # (F, C) float64, one column per channel, degrees / file units
    source: str = ""
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @property
    def fps(self) -> float:
        """1 / Frame Time, snapped to a whole number within 0.01 % (0.0333333 s -> 30)."""
        rate = 1.0 / self.frame_time
        return float(round(rate)) if abs(rate - round(rate)) < 1e-4 * rate else rate

    @property
    def num_frames(self) -> int:
        return len(self.motion)

    @property
    def names(self) -> list[str]:
        return [j.name for j in self.joints]

    def local_rotations(self, frames: np.ndarray | None = None) -> np.ndarray:
        """(F, B, 3, 3) each joint's rotation in its parent's frame, from its channels: every
        frame, or the rows `frames` (an index array) only. The k-th rotation channels of all
        joints about one axis are applied together (a few numpy calls for any skeleton)."""
        motion = self.motion if frames is None else self.motion[frames]
        out = np.broadcast_to(np.eye(3), (len(motion), len(self.joints), 3, 3)).copy()
        for (_, axis), (joints, columns) in self._channel_groups("rotation").items():
            turn = axis_rotation(axis, np.radians(motion[:, columns]))
            out[:, joints] = out[:, joints] @ turn
        return out

    def local_translations(self, frames: np.ndarray | None = None) -> np.ndarray:
        """(F, B, 3) each joint's origin in its parent's frame: the OFFSET, or the position
        channels where the joint has them (every frame, or the rows `frames`)."""
        motion = self.motion if frames is None else self.motion[frames]
        out = np.broadcast_to(np.array([j.offset for j in self.joints]),
                              (len(motion), len(self.joints), 3)).copy()
        for (_, axis), (joints, columns) in self._channel_groups("position").items():
            out[:, joints, axis] = motion[:, columns]
        return out

    def _channel_groups(self, kind: str) -> dict[tuple[int, int], tuple[np.ndarray, np.ndarray]]:
        """(k, axis) -> the joints whose k-th `kind` channel is about/along `axis`, and the
        motion columns of those channels; in k order (rotations compose in their order)."""
        groups: dict[tuple[int, int], tuple[list[int], list[int]]] = {}
        for b, joint in enumerate(self.joints):
            k = 0
            for c, channel in enumerate(joint.channels):
                if channel.endswith(kind):
                    joints, columns = groups.setdefault((k, "XYZ".index(channel[0])), ([], []))
                    joints.append(b)
                    columns.append(joint.first_channel + c)
                    k += 1
        return {key: (np.array(j), np.array(c)) for key, (j, c) in sorted(groups.items())}

    def forward_kinematics(self, local: np.ndarray | None = None,
                           trans: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The file's own FK: (F, B, 3, 3) world rotations and (F, B, 3) world positions, from
        the file's channels or from given local rotations and translations (a resampled copy).
        One depth of the tree at a time: a wide skeleton costs a few numpy calls."""
        local = self.local_rotations() if local is None else local
        trans = self.local_translations() if trans is None else trans
        rot = np.empty_like(local)
        pos = np.empty_like(trans)
        turning = self.turning()
        for level in self.levels():
            if len(level) == 1:  # a chain: plain indexing is several times cheaper
                b = int(level[0])
                p = self.joints[b].parent
                if p < 0:
                    rot[:, b], pos[:, b] = local[:, b], trans[:, b]
                else:
                    np.matmul(rot[:, p], local[:, b], out=rot[:, b])
                    pos[:, b] = pos[:, p] + np.einsum("fij,fj->fi", rot[:, p], trans[:, b])
                continue
            parents = np.array([self.joints[b].parent for b in level])
            if parents[0] < 0:  # the roots (one, in a parsed file)
                rot[:, level], pos[:, level] = local[:, level], trans[:, level]
                continue
            above = rot[:, parents]
            turns = turning[level]
            rot[:, level] = above
            if turns.any():  # a joint without rotation channels turns with its parent
                rot[:, level[turns]] = above[:, turns] @ local[:, level[turns]]
            pos[:, level] = pos[:, parents] + np.einsum("fnij,fnj->fni", above, trans[:, level])
        return rot, pos

    def turning(self) -> np.ndarray:
        """(B,) bool: the joints whose local rotation can differ from the identity (those with
        rotation channels); FK lets the others turn with their parent."""
        return np.array([any(c.endswith("rotation") for c in j.channels) for j in self.joints],
                        dtype=bool)

    def levels(self) -> list[np.ndarray]:
        """Joint indices by depth in the tree, the root's first (parents come before children
        in a BVH, so each depth follows the one above it)."""
        depth = np.zeros(len(self.joints), dtype=np.intp)
        for b, joint in enumerate(self.joints):
            depth[b] = depth[joint.parent] + 1 if joint.parent >= 0 else 0
        order = np.argsort(depth, kind="stable")
        return np.split(order, np.flatnonzero(np.diff(depth[order])) + 1)

    def rest_positions(self) -> np.ndarray:
        """(B, 3) joint positions with every rotation zero, from the OFFSETs alone."""
        pos = np.zeros((len(self.joints), 3))
        for b, joint in enumerate(self.joints):
            pos[b] = joint.offset + (pos[joint.parent] if joint.parent >= 0 else 0.0)
        return pos


def axis_rotation(axis: int, angle: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations by `angle` radians about body axis 0, 1 or 2 (right-handed)."""
    angle = np.asarray(angle, dtype=np.float64)
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros((*angle.shape, 3, 3))
    i, j = (axis + 1) % 3, (axis + 2) % 3
    out[..., axis, axis] = 1.0
    out[..., i, i] = c
    out[..., j, j] = c
    out[..., i, j] = -s
    out[..., j, i] = s
    return out


class _Tokens:
    """Whitespace-separated tokens of the HIERARCHY part, with their line and column."""

    def __init__(self, lines: list[str], source: str) -> None:
        self.items = [(m.group(), n + 1, m.start() + 1)
                      for n, line in enumerate(lines) for m in _TOKEN.finditer(line)]
        self.pos = 0
        self.source = source

    def error(self, message: str) -> ParseError:
        if self.pos < len(self.items):
            _, line, col = self.items[self.pos]
        else:
            line, col = (self.items[-1][1] if self.items else 1), 0
        return ParseError(message, self.source, line, col)

    def peek(self) -> str:
        return self.items[self.pos][0] if self.pos < len(self.items) else ""

    def take(self, expected: str | None = None, what: str = "more") -> str:
        """The next token; if `expected` is given it must be that keyword (any case)."""
        if self.pos >= len(self.items):
            raise self.error(f"unexpected end of file (expected {expected or what})")
        token = self.items[self.pos][0]
        if expected is not None and token.upper() != expected.upper():
            raise self.error(f"expected {expected!r}, found {token!r}")
        self.pos += 1
        return token

    def number(self, what: str) -> float:
        token = self.peek()
        try:
            value = float(token)
        except ValueError:
            raise self.error(f"{what}: {printable(token[:40])!r} is not a number") from None
        if not np.isfinite(value):
            raise self.error(f"{what}: {printable(token[:40])!r} is not finite")
        if abs(value) > MAX_VALUE:
            raise self.error(f"{what}: {value:g} is beyond ±{MAX_VALUE:g} (MAX_VALUE)")
        self.pos += 1
        return value

    def line(self) -> int:
        return self.items[min(self.pos, len(self.items) - 1)][1] if self.items else 1


def _open_joint(tok: _Tokens, joints: list[BvhJoint], parent: int, columns: int) -> int:
    """A ROOT/JOINT's name, `{`, OFFSET and CHANNELS (its keyword already taken): appends the
    joint and returns the channel count so far."""
    if len(joints) >= MAX_JOINTS:
        tok.pos -= 1
        raise tok.error(f"more than {MAX_JOINTS:,} joints (MAX_JOINTS)")
    name = tok.take(what="a joint name")
    if name == "{":
        tok.pos -= 1
        raise tok.error("a joint needs a name")
    name = printable(name)  # a name is printed in reports: no terminal escape of it, raw
    tok.take("{")
    tok.take("OFFSET")
    offset = np.array([tok.number(f"OFFSET of {name}") for _ in range(3)])
    channels: tuple[str, ...] = ()
    if tok.peek().upper() == "CHANNELS":
        tok.take()
        count = tok.number(f"CHANNELS of {name}")
        if count != int(count) or not 0 <= count <= 6:
            tok.pos -= 1
            raise tok.error(f"CHANNELS of {name}: {count:g} is not a count from 0 to 6")
        names = []
        for _ in range(int(count)):
            channel = tok.take(what="a channel name")
            fixed = channel[0].upper() + channel[1:].lower()
            if fixed not in _CHANNELS or fixed in names:
                tok.pos -= 1
                raise tok.error(f"{name}: {printable(channel)!r} is not a channel (or repeats "
                                "one)")
            names.append(fixed)
        channels = tuple(names)
    joints.append(BvhJoint(name, parent, offset, channels, columns))
    return columns + len(channels)


def _parse_skeleton(tok: _Tokens) -> tuple[list[BvhJoint], int]:
    """The ROOT block and every joint inside it, read with a stack of open joints (no
    recursion: a hierarchy may be as deep as MAX_JOINTS). Returns the joints, parents first,
    and the number of channels."""
    tok.take("ROOT")
    joints: list[BvhJoint] = []
    columns = _open_joint(tok, joints, -1, 0)
    open_joints = [0]
    while open_joints:
        index = open_joints[-1]
        word = tok.peek().upper()
        tok.take(what="'}'")
        if word == "}":
            open_joints.pop()
        elif word == "JOINT":
            columns = _open_joint(tok, joints, index, columns)
            open_joints.append(len(joints) - 1)
        elif word == "END":
            tok.take("Site")
            tok.take("{")
            tok.take("OFFSET")
            name = joints[index].name
            joints[index].end = np.array([tok.number(f"End Site of {name}") for _ in range(3)])
            tok.take("}")
        else:
            tok.pos -= 1
            raise tok.error(f"expected JOINT, End Site or '}}' in {joints[index].name}, found "
                            f"{printable(word)!r}")
    return joints, columns


def _header_value(lines: list[str], n: int, key: re.Pattern[str], what: str,
                  source: str, last: int) -> str:
    """The value after `Frames:` or `Frame Time:` on line n (0-based); any spaces or tabs
    around the words and the colon. `last`: the file's last line (1-based), for an error at
    its end."""
    match = key.match(lines[n]) if n < len(lines) else None
    if match is None:
        found = lines[n].strip()[:30] if n < len(lines) else ""
        found = repr(printable(found)) if found else "the end of the file"
        raise ParseError(f"expected '{what}', found {found}", source, min(n + 1, last), 1)
    return match.group(1).strip()


def parse_bvh(text: str, source: str = "<bvh>") -> Bvh:
    """Parse BVH text (see the module docstring for what is accepted)."""
    text = text.removeprefix("\ufeff")
    if "\r" in text:  # Windows and old Mac line ends: lines end at "\n" below
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    found = _MOTION.search(text)
    if found is None:
        raise ParseError("no MOTION section", source, _line_count(text) or 1, 0)
    motion_at = text.count("\n", 0, found.start())  # 0-based line of MOTION
    tok = _Tokens(text[:found.start()].split("\n"), source)
    tok.take("HIERARCHY")
    joints, columns = _parse_skeleton(tok)
    if tok.peek():
        raise tok.error(f"expected MOTION after the skeleton, found {printable(tok.peek())!r}")
    after = text[found.end() + 1:].split("\n", 2)  # Frames, Frame Time, the motion rows
    header = [""] * (motion_at + 1) + after[:2]
    last = _line_count(text)
    frames_text = _header_value(header, motion_at + 1, _FRAMES, "Frames:", source, last)
    time_text = _header_value(header, motion_at + 2, _FRAME_TIME, "Frame Time:", source, last)
    try:
        declared = int(frames_text)
        frame_time = float(time_text)
    except ValueError:
        raise ParseError(f"bad frame count or frame time: {printable(frames_text)!r}, "
                         f"{printable(time_text)!r}", source, motion_at + 2, 1) from None
    if not (np.isfinite(frame_time) and frame_time > 0):
        raise ParseError(f"frame time {printable(time_text)} is not a positive number", source,
                         motion_at + 3, 1)
    if not FRAME_TIMES[0] <= frame_time <= FRAME_TIMES[1]:
        raise ParseError(f"frame time {frame_time:g} s is outside {FRAME_TIMES[0]:g} to "
                         f"{FRAME_TIMES[1]:g} s ({1 / FRAME_TIMES[1]:g} to "
                         f"{1 / FRAME_TIMES[0]:,.0f} frames per second)", source, motion_at + 3,
                         1)
    block = after[2] if len(after) > 2 else ""
    rows = _bulk_rows(block, columns)
    if rows is None:  # not plain numbers in rows of the right length: find the line
        rows = _motion_rows(block.split("\n"), motion_at + 3, columns, source)
    bvh = Bvh(joints, frame_time, rows, source=source)
    if declared != len(rows):
        bvh.diagnostics.append(Diagnostic("bvh/frame-count",
                                          f"Frames says {declared}, the file has {len(rows)}",
                                          source))
    if not len(rows):
        raise ParseError("the motion has no frames", source, motion_at + 2, 1)
    return bvh


def _line_count(text: str) -> int:
    return text.count("\n") + (1 if text and not text.endswith("\n") else 0)


def _bulk_rows(block: str, columns: int) -> np.ndarray | None:
    """The motion rows parsed at once (numpy's C reader), or None when the block is anything
    but numbers, `columns` to a line (the line reader then finds the line that is wrong).
    A 6 MB take of one-channel rows parses in 0.6 s instead of 5."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "input contained no data": said below
            rows = np.loadtxt(io.StringIO(block), dtype=np.float64, comments=None, ndmin=2)
    except ValueError:
        return None
    if not rows.size:
        return np.zeros((0, columns))
    if rows.shape[1] != columns or not (np.abs(rows) <= MAX_VALUE).all():  # NaN fails too
        return None
    return rows


def _motion_rows(lines: list[str], start: int, columns: int, source: str) -> np.ndarray:
    """The motion rows line by line (`lines` begin at 0-based file line `start`), raising
    ParseError at the first bad one."""
    rows = []
    for k, line in enumerate(lines):
        if not line.strip():
            continue
        n = start + k
        try:
            row = np.array(line.split(), dtype=np.float64)
        except ValueError:
            bad = next(t for t in line.split() if not _is_number(t))
            raise ParseError(f"{printable(bad[:40])!r} is not a number", source, n + 1,
                             line.index(bad) + 1) from None
        if len(row) != columns:
            raise ParseError(f"frame has {len(row)} values, the skeleton has {columns} channels",
                             source, n + 1, 1)
        if not np.isfinite(row).all():
            raise ParseError("frame has a value that is not finite", source, n + 1, 1)
        if (np.abs(row) > MAX_VALUE).any():
            raise ParseError(f"frame has a value beyond ±{MAX_VALUE:g} (MAX_VALUE)", source,
                             n + 1, 1)
        rows.append(row)
    return np.array(rows).reshape(-1, columns)


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def read_bvh(path: str | Path) -> Bvh:
    """Read a .bvh file (ParseError for a malformed one, SourceError if it cannot be read, is
    not a regular file or is over MAX_BYTES)."""
    data = read_input(path, MAX_BYTES, "BVH file")
    return parse_bvh(data.decode("utf-8", errors="replace"), str(path))
