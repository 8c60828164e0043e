"""Read a BVH (Biovision Hierarchy) file: the skeleton, the motion, and the file's own FK.

What the reader accepts (docs/interchange.md, "BVH in"):

* each joint's own CHANNELS line: any subset and order of `X/Y/Zposition` and `X/Y/Zrotation`;
  rotations are degrees about the joint's parent-frame axes, the first listed is the outermost
  (R = R1·R2·R3 acting on column vectors);
* a root with or without position channels; position channels of any joint replace its OFFSET
  (most files give them only to the root, whose OFFSET is then zero or the same point);
* `End Site` blocks (kept as the joint's `end` offset), any units (offsets are kept as written),
  `Frame Time` in seconds.

A malformed file raises ParseError with its line and column.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from snhc.content.diagnostics import Diagnostic
from snhc.content.errors import ParseError, SourceError

_CHANNELS = {f"{a}{kind}" for a in "XYZ" for kind in ("position", "rotation")}
_TOKEN = re.compile(r"\S+")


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

    def local_rotations(self) -> np.ndarray:
        """(F, B, 3, 3) each joint's rotation in its parent's frame, from its channels."""
        frames = self.num_frames
        out = np.broadcast_to(np.eye(3), (frames, len(self.joints), 3, 3)).copy()
        for b, joint in enumerate(self.joints):
            for k, channel in enumerate(joint.channels):
                if channel.endswith("rotation"):
                    angle = np.radians(self.motion[:, joint.first_channel + k])
                    out[:, b] = out[:, b] @ axis_rotation("xyz".index(channel[0].lower()), angle)
        return out

    def local_translations(self) -> np.ndarray:
        """(F, B, 3) each joint's origin in its parent's frame: the OFFSET, or the position
        channels where the joint has them."""
        out = np.broadcast_to(np.array([j.offset for j in self.joints]),
                              (self.num_frames, len(self.joints), 3)).copy()
        for b, joint in enumerate(self.joints):
            for k, channel in enumerate(joint.channels):
                if channel.endswith("position"):
                    out[:, b, "XYZ".index(channel[0])] = self.motion[:, joint.first_channel + k]
        return out

    def forward_kinematics(self, local: np.ndarray | None = None,
                           trans: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The file's own FK: (F, B, 3, 3) world rotations and (F, B, 3) world positions, from
        the file's channels or from given local rotations and translations (a resampled copy)."""
        local = self.local_rotations() if local is None else local
        trans = self.local_translations() if trans is None else trans
        rot = np.empty_like(local)
        pos = np.empty_like(trans)
        for b, joint in enumerate(self.joints):  # parents come before children in a BVH
            if joint.parent < 0:
                rot[:, b], pos[:, b] = local[:, b], trans[:, b]
            else:
                p = joint.parent
                rot[:, b] = rot[:, p] @ local[:, b]
                pos[:, b] = pos[:, p] + np.einsum("fij,fj->fi", rot[:, p], trans[:, b])
        return rot, pos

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
            raise self.error(f"{what}: {token!r} is not a number") from None
        if not np.isfinite(value):
            raise self.error(f"{what}: {token!r} is not finite")
        self.pos += 1
        return value

    def line(self) -> int:
        return self.items[min(self.pos, len(self.items) - 1)][1] if self.items else 1


def _parse_joint(tok: _Tokens, joints: list[BvhJoint], parent: int, columns: int) -> int:
    """One ROOT/JOINT block (its keyword already taken); returns the channel count so far."""
    name = tok.take(what="a joint name")
    if name == "{":
        tok.pos -= 1
        raise tok.error("a joint needs a name")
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
                raise tok.error(f"{name}: {channel!r} is not a channel (or repeats one)")
            names.append(fixed)
        channels = tuple(names)
    index = len(joints)
    joints.append(BvhJoint(name, parent, offset, channels, columns))
    columns += len(channels)
    while (word := tok.peek().upper()) != "}":
        tok.take()
        if word == "JOINT":
            columns = _parse_joint(tok, joints, index, columns)
        elif word == "END":
            tok.take("Site")
            tok.take("{")
            tok.take("OFFSET")
            joints[index].end = np.array([tok.number(f"End Site of {name}") for _ in range(3)])
            tok.take("}")
        else:
            tok.pos -= 1
            raise tok.error(f"expected JOINT, End Site or '}}' in {name}, found {word or 'EOF'!r}")
    tok.take("}")
    return columns


def _header_value(lines: list[str], n: int, key: str, source: str) -> str:
    if n >= len(lines) or not lines[n].strip().lower().startswith(key.lower()):
        found = lines[n].strip()[:30] if n < len(lines) else "end of file"
        raise ParseError(f"expected '{key}', found {found!r}", source, n + 1, 1)
    return lines[n].split(":", 1)[1].strip() if ":" in lines[n] else ""


def parse_bvh(text: str, source: str = "<bvh>") -> Bvh:
    """Parse BVH text (see the module docstring for what is accepted)."""
    lines = text.splitlines()
    motion_at = next((n for n, line in enumerate(lines) if line.strip().upper() == "MOTION"), None)
    if motion_at is None:
        raise ParseError("no MOTION section", source, len(lines) or 1, 0)
    tok = _Tokens(lines[:motion_at], source)
    tok.take("HIERARCHY")
    tok.take("ROOT")
    joints: list[BvhJoint] = []
    columns = _parse_joint(tok, joints, -1, 0)
    if tok.peek():
        raise tok.error(f"expected MOTION after the skeleton, found {tok.peek()!r}")
    frames_text = _header_value(lines, motion_at + 1, "Frames:", source)
    time_text = _header_value(lines, motion_at + 2, "Frame Time:", source)
    try:
        declared = int(frames_text)
        frame_time = float(time_text)
    except ValueError:
        raise ParseError(f"bad frame count or frame time: {frames_text!r}, {time_text!r}",
                         source, motion_at + 2, 1) from None
    if not (np.isfinite(frame_time) and frame_time > 0):
        raise ParseError(f"frame time {time_text} is not positive", source, motion_at + 3, 1)
    rows = _motion_rows(lines, motion_at + 3, columns, source)
    bvh = Bvh(joints, frame_time, rows, source=source)
    if declared != len(rows):
        bvh.diagnostics.append(Diagnostic("bvh/frame-count",
                                          f"Frames says {declared}, the file has {len(rows)}",
                                          source))
    if not len(rows):
        raise ParseError("the motion has no frames", source, motion_at + 2, 1)
    return bvh


def _motion_rows(lines: list[str], start: int, columns: int, source: str) -> np.ndarray:
    rows = []
    for n in range(start, len(lines)):
        if not lines[n].strip():
            continue
        try:
            row = np.array(lines[n].split(), dtype=np.float64)
        except ValueError:
            bad = next(t for t in lines[n].split() if not _is_number(t))
            raise ParseError(f"{bad!r} is not a number", source, n + 1,
                             lines[n].index(bad) + 1) from None
        if len(row) != columns:
            raise ParseError(f"frame has {len(row)} values, the skeleton has {columns} channels",
                             source, n + 1, 1)
        if not np.isfinite(row).all():
            raise ParseError("frame has a value that is not finite", source, n + 1, 1)
        rows.append(row)
    return np.array(rows).reshape(-1, columns)


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def read_bvh(path: str | Path) -> Bvh:
    """Read a .bvh file (ParseError for a malformed one, SourceError if it cannot be read)."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8", errors="replace")
    except OSError as exc:
        raise SourceError(f"{path}: cannot read: {exc.strerror or exc}") from None
    return parse_bvh(text, str(path))
