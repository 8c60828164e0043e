"""Reading `.bap` text files: a bulk numpy reader and a line-by-line streaming reader.

Both follow one rule (docs/bap-files.md, after ../shared/docs/mpeg4/bap-format.md §1.4):
`#` comments and blank lines anywhere; a header `version name fps nframes`; then per frame a
mask line (186 or 296 tokens of 0/1, counted, never taken from the version) and a values line
(the frame number, then one integer per set mask bit in BAP order). Masked-out BAPs hold their
previous value, starting from zeros.

`read_bap` parses in bulk with numpy. When the bulk checks fail it re-reads the text with the
line parser, which finds the exact line and frame of the problem (or, with `lenient=True`,
skips bad frames). So both readers always agree.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np

from snhc.content.arguments import path_argument
from snhc.content.bap.checks import file_warnings
from snhc.content.bap.clip import BapClip, BapFrame, BapHeader
from snhc.content.bap.layouts import LAYOUTS
from snhc.content.bap.table import BAPS, NUM_BAPS, NUM_STANDARD
from snhc.content.diagnostics import Diagnostic
from snhc.content.errors import ConfigError, ParseError
from snhc.content.files import read_input

MASK_LENGTHS = (NUM_STANDARD, NUM_BAPS)
MAX_DIGITS = 10  # 32-bit values (Visage reads them with %d) have at most 10 digits
VALUE_LIMIT = 10**MAX_DIGITS - 1  # so the bulk parser never meets a value int64 cannot hold
FAP_MASK_LENGTH = 68  # a .fap file (face animation) has the same layout with 68 FAPs
UNITS = ("standard", "vreng")
LAYOUT_NAMES = ("standard", *LAYOUTS)

# VREng's 3.2 unit is 1e5 = 180 degrees (one unit = pi * 1e-5 rad), so one VREng unit is pi
# standard units. Its translations are divided by 300 into its metre-sized model: 10/3 mm.
_VRENG_FACTOR = np.array(
    [math.pi if b.kind == "rotation" else 10 / 3 if b.kind == "translation" else 1.0
     for b in BAPS]
)
_TOKEN = re.compile(r"\S+")


# --------------------------------------------------------------------------- the line parser


def _token_column(text: str, k: int) -> int:
    """1-based column of the k-th (0-based) whitespace-separated token of a line."""
    for i, m in enumerate(_TOKEN.finditer(text)):
        if i == k:
            return m.start() + 1
    return len(text) + 1


def _parse_header(text: str, file: str, line: int) -> BapHeader:
    tokens = text.split()
    if len(tokens) != 4:
        raise ParseError(
            f"the header must be 'version name fps nframes' (4 fields), found {len(tokens)}: "
            f"{text[:60]!r}", file, line, 1)
    version, name, fps_text, n_text = tokens
    try:
        fps = float(fps_text)
    except ValueError:
        fps = float("nan")
    if not math.isfinite(fps) or fps <= 0:
        raise ParseError(f"the header's frame rate {fps_text!r} is not a positive number",
                         file, line, _token_column(text, 2))
    try:
        nframes = int(n_text)
    except ValueError:
        raise ParseError(f"the header's frame count {n_text!r} is not an integer",
                         file, line, _token_column(text, 3)) from None
    return BapHeader(version, name, fps, nframes, line)


class BapFrameReader(Iterator[BapFrame]):
    """Streaming reader: iterate over a live source of lines, one `BapFrame` at a time.

    `.header` is known once the header line has been read (after the first `next()`).
    Problems raise `ParseError` naming the line and the frame; with `lenient=True` a bad frame
    is skipped instead, counted in `.skipped` and summed up in `.diagnostics` at the end.
    """

    def __init__(self, lines: Iterable[str], *, file: str = "<stream>", lenient: bool = False,
                 unit: str = "standard", layout: str = "standard") -> None:
        _check_options(unit, layout)
        self.file = str(file)
        self.lenient = lenient
        self.unit = unit
        self.layout = layout
        self.header: BapHeader | None = None
        self.nbaps: int | None = None
        self.diagnostics: list[Diagnostic] = []
        self.skipped = 0
        self.skipped_lines: list[int] = []  # the line of each skipped problem
        self.comments: list[str] = []
        self._first_problem = ""
        self._lines = enumerate(lines, 1)
        self._raw = np.zeros(NUM_BAPS, dtype=np.int64)  # held values, file numbering and unit
        self._index = 0  # frames accepted so far
        self._done = False

    def __iter__(self) -> BapFrameReader:
        return self

    def __next__(self) -> BapFrame:
        if self._done:
            raise StopIteration
        mask_line: tuple[int, str] | None = None
        for line_no, raw in self._lines:
            text = _without_bom(raw.strip()) if line_no == 1 else raw.strip()
            if not text or text[0] == "#":
                if text:
                    self.comments.append(text)
                continue
            if self.header is None:
                self.header = _parse_header(text, self.file, line_no)
            elif mask_line is None:
                if self.lenient and not _only_bits(text):
                    self._skip(ParseError("a values line where a mask line was expected",
                                          self.file, line_no, 1))
                else:
                    mask_line = (line_no, text)
            elif _looks_like_mask(text):  # the pending mask line has no values line
                self._orphan(mask_line, line_no)
                mask_line = (line_no, text)
            else:
                frame = self._frame(mask_line, (line_no, text))
                mask_line = None
                if frame is not None:
                    return frame
        self._end(mask_line)
        raise StopIteration

    # -- one record

    def _frame(self, mask_line: tuple[int, str], values_line: tuple[int, str]) -> BapFrame | None:
        """Check one mask + values record; return its frame, or None when it was skipped."""
        try:
            return self._accept(mask_line, values_line)
        except ParseError as exc:
            self._skip(exc)
            return None

    def _skip(self, exc: ParseError) -> None:
        """Raise, or in lenient mode count the problem and go on."""
        if not self.lenient:
            raise exc
        self.skipped += 1
        self.skipped_lines.append(exc.line)
        self._first_problem = self._first_problem or str(exc)

    def _orphan(self, mask_line: tuple[int, str], next_line: int) -> None:
        self._skip(ParseError(f"frame index {self._index}: this mask line has no values line "
                              f"(line {next_line} is another mask line)", self.file,
                              mask_line[0], 1))

    def _accept(self, mask_line: tuple[int, str], values_line: tuple[int, str]) -> BapFrame:
        (m_no, m_text), (v_no, v_text) = mask_line, values_line
        v_tokens = v_text.split()
        where = self._where(v_tokens)
        bits = _grid_mask(m_text)
        if bits is None:
            mask_tokens = m_text.split()
            bad = next((k for k, t in enumerate(mask_tokens) if t not in ("0", "1")), None)
            if bad is not None:
                raise ParseError(f"{where}: mask token {mask_tokens[bad]!r} is not 0 or 1",
                                 self.file, m_no, _token_column(m_text, bad))
            bits = np.array([t == "1" for t in mask_tokens], dtype=bool)
        count = len(bits)
        if count not in MASK_LENGTHS:
            header = self.header
            fap = (f"; with version {header.version} this is a .fap (face animation) file, "
                   "not a BAP file" if count == FAP_MASK_LENGTH and header is not None
                   and self._is_fap() else "")
            raise ParseError(f"{where}: the mask line has {count} tokens; expected 186 or "
                             f"296{fap}", self.file, m_no, 1)
        if self.nbaps is not None and count != self.nbaps:
            raise ParseError(f"{where}: the mask line has {count} tokens but earlier frames "
                             f"have {self.nbaps}", self.file, m_no, 1)
        mask = np.zeros(NUM_BAPS, dtype=bool)
        mask[:count] = bits
        values = self._values(v_tokens, v_text, v_no, where)
        wanted = int(mask.sum())
        if len(values) - 1 != wanted:
            raise ParseError(f"{where}: the values line has {len(values) - 1} values after the "
                             f"frame number; its mask selects {wanted}", self.file, v_no, 1)
        self.nbaps = count
        self._raw[mask] = values[1:]
        frame = self._convert(self._index, int(values[0]), mask, self._raw.copy(), v_no)
        self._index += 1
        return frame

    def _is_fap(self) -> bool:
        return self.header is not None and self.header.version.startswith("2.")

    def _where(self, v_tokens: list[str]) -> str:
        number = v_tokens[0] if v_tokens else "?"
        return f"frame index {self._index} (frame number {number})"

    def _values(self, tokens: list[str], text: str, line: int, where: str) -> np.ndarray:
        if not tokens:
            raise ParseError(f"{where}: the values line is empty", self.file, line, 1)
        if _INT_LINE.match(text) is None:  # the regular expression also bounds the digits
            k = next(k for k, t in enumerate(tokens) if not _is_int(t))
            what = "frame number" if k == 0 else "value"
            problem = "is not an integer" if _INT.match(tokens[k]) is None else \
                f"has more than {MAX_DIGITS} digits: not a BAP value"
            raise ParseError(f"{where}: {what} {tokens[k]!r} {problem}", self.file, line,
                             _token_column(text, k))
        return np.array(tokens, dtype=np.int64)

    def _convert(self, index: int, number: int, mask: np.ndarray, values: np.ndarray,
                 line: int) -> BapFrame:
        if self.layout != "standard":
            values, mask = LAYOUTS[self.layout].convert(values, mask)
        if self.unit == "vreng":
            values = np.rint(values * _VRENG_FACTOR).astype(np.int64)
        return BapFrame(index, number, mask, values, line)

    # -- the end of the input

    def _end(self, mask_line: tuple[int, str] | None) -> None:
        self._done = True
        if self.header is None:
            raise ParseError("empty file: no header line 'version name fps nframes'",
                             self.file, 1, 0)
        if mask_line is not None:
            msg = (f"truncated file: frame index {self._index} has a mask line but no "
                   f"values line")
            self._skip(ParseError(msg, self.file, mask_line[0], 1))
        if self.skipped:
            lines = ", ".join(map(str, self.skipped_lines[:10]))
            more = ", ..." if self.skipped > 10 else ""
            at = "line" if self.skipped == 1 else "lines"
            self.diagnostics.append(Diagnostic(
                "bap/skipped-frames", f"skipped {self.skipped} malformed frame(s) (lenient) at "
                f"{at} {lines}{more}; the first: {self._first_problem}", self.file))


_INT = re.compile(r"[+-]?[0-9]+\Z")
_BAP_INT = rf"[+-]?0*[0-9]{{1,{MAX_DIGITS}}}"  # leading zeros do not count, as for the bulk
_INT_LINE = re.compile(rf"{_BAP_INT}(?:\s+{_BAP_INT})*\Z")
_SHORTEST_MASK = 2 * NUM_STANDARD - 1  # characters of a single-spaced 186-token mask


def _without_bom(text: str) -> str:
    """A byte order mark, decoded (U+FEFF) or read as latin-1 bytes, is not part of line 1."""
    return text.removeprefix("\ufeff").removeprefix("\xef\xbb\xbf")


def _is_int(token: str) -> bool:
    """An integer of at most MAX_DIGITS digits (stricter than int(): no "1_000", no spaces)."""
    return _INT.match(token) is not None and len(token.lstrip("+-").lstrip("0")) <= MAX_DIGITS


def _only_bits(text: str) -> bool:
    return set(text.split()) <= {"0", "1"}


def _grid_mask(text: str) -> np.ndarray | None:
    """The bits of a single-spaced mask line ("0 1 0 ..."), or None for any other line."""
    if len(text) % 2 == 0:
        return None
    digits = text[0::2]  # plain string slicing: far cheaper than numpy for one short line
    if text[1::2].count(" ") != len(text) // 2 or \
            digits.count("0") + digits.count("1") != len(digits):
        return None
    return np.frombuffer(digits.encode("ascii"), dtype=np.uint8) == 49


def _looks_like_mask(text: str) -> bool:
    if len(text) < _SHORTEST_MASK:  # most values lines: no need to split them
        return False
    tokens = text.split()
    return len(tokens) in MASK_LENGTHS and set(tokens) <= {"0", "1"}


def _check_options(unit: str, layout: str) -> None:
    """The reading options, checked where they are taken (the CLI's --unit/--layout too)."""
    if unit not in UNITS:
        raise ConfigError(f"unit {unit!r} is not one of {', '.join(UNITS)}")
    if layout not in LAYOUT_NAMES:
        raise ConfigError(f"layout {layout!r} is not one of {', '.join(LAYOUT_NAMES)}")


def iter_bap_frames(lines: Iterable[str], *, file: str = "<stream>", lenient: bool = False,
                    unit: str = "standard", layout: str = "standard") -> BapFrameReader:
    """Stream frames from any iterable of lines (an open file, a socket's lines, a list).

    Yields `BapFrame`s whose `values` hold the full 296-BAP state after each frame (standard
    numbering and units after the `unit`/`layout` options). The returned reader carries
    `.header`, `.nbaps`, `.skipped` and `.diagnostics`.
    """
    return BapFrameReader(lines, file=file, lenient=lenient, unit=unit, layout=layout)


# --------------------------------------------------------------------------- the bulk reader


class _Fallback(Exception):
    """The bulk checks failed: re-read with the line parser to locate the problem."""


# Byte classes for the bulk checks: 0 whitespace, 1 digit, 2 sign, 3 anything else.
_CLASS = np.full(256, 3, dtype=np.uint8)
_CLASS[[9, 10, 11, 12, 13, 32]] = 0
_CLASS[48:58] = 1
_CLASS[[43, 45]] = 2


def _per_line(buf: np.ndarray, flags: np.ndarray) -> np.ndarray:
    """How many flagged bytes each newline-separated line of `buf` holds."""
    ends = np.append(np.flatnonzero(buf == 10), len(buf))
    return np.diff(np.searchsorted(np.flatnonzero(flags), ends), prepend=0)


def _bulk_masks(lines: list[str]) -> tuple[np.ndarray, int]:
    """All mask lines at once -> ((F, M) bool, M); every token must be a single 0 or 1."""
    if not lines:
        return np.zeros((0, NUM_STANDARD), dtype=bool), NUM_STANDARD
    width = len(lines[0])
    m = (width + 1) // 2
    if m in MASK_LENGTHS and set(map(len, lines)) == {width}:
        # The common case: single spaces, so the text is an (F, 2M) grid of "b " cells.
        grid = np.frombuffer(("\n".join(lines) + "\n").encode("latin-1", "replace"),
                             dtype=np.uint8).reshape(len(lines), 2 * m)
        bits = grid[:, 0::2]
        if (grid[:, 1:-1:2] == 32).all() and ((bits == 48) | (bits == 49)).all():
            return bits == 49, m
    buf = np.frombuffer("\n".join(lines).encode("latin-1", "replace"), dtype=np.uint8)
    solid = _CLASS.take(buf) != 0
    if ((buf[solid] != 48) & (buf[solid] != 49)).any() or (solid[1:] & solid[:-1]).any():
        raise _Fallback
    counts = _per_line(buf, solid)
    m = int(counts[0])
    if m not in MASK_LENGTHS or (counts != m).any():
        raise _Fallback
    return (buf[solid] == 49).reshape(len(lines), m), m


def _bulk_values(lines: list[str], wanted: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All values lines at once -> (frame numbers (F,), the values in file order)."""
    text = "\n".join(lines)
    buf = np.frombuffer(text.encode("latin-1", "replace"), dtype=np.uint8)
    cls = _CLASS.take(buf)
    if (cls == 3).any():
        raise _Fallback
    solid = cls != 0
    start = solid.copy()
    start[1:] &= ~solid[:-1]
    sign = cls == 2
    # every token is [+-]?[0-9]+: a sign leads its token and a digit follows it
    if (sign & ~start).any() or sign[-1:].any() or (cls[1:][sign[:-1]] != 1).any():
        raise _Fallback
    counts = _per_line(buf, start) if len(lines) else np.zeros(0, dtype=np.int64)
    if (counts != wanted + 1).any():
        raise _Fallback
    flat = np.fromstring(text, dtype=np.int64, sep=" ") if len(text) else np.zeros(0, np.int64)
    if len(flat) != counts.sum() or (flat > VALUE_LIMIT).any() or (flat < -VALUE_LIMIT).any():
        raise _Fallback  # np.fromstring saturates a too-large value: the line parser names it
    firsts = np.cumsum(counts) - counts
    keep = np.ones(len(flat), dtype=bool)
    keep[firsts] = False
    return flat[firsts], flat[keep]


def _hold(raw: np.ndarray, masks: np.ndarray) -> np.ndarray:
    """Forward-fill in place: each BAP keeps its last masked value; zeros before the first.
    `raw` holds the file's values where masked and zeros elsewhere."""
    cols = np.flatnonzero(masks.any(axis=0))  # the other columns are zeros already
    if len(cols) == 0:
        return raw
    frames = np.arange(len(raw))[:, None]
    last = np.where(masks[:, cols], frames, -1)
    np.maximum.accumulate(last, axis=0, out=last)
    picked = np.take_along_axis(raw[:, cols], np.maximum(last, 0), axis=0)
    raw[:, cols] = np.where(last >= 0, picked, 0)
    return raw


def _read_bulk(text: str, file: str) -> tuple[BapHeader, int, np.ndarray, np.ndarray,
                                               np.ndarray, list[str]]:
    lines = text.splitlines()
    content = [s for raw in lines if (s := raw.strip()) and s[0] != "#"]
    comments = [s for raw in lines if (s := raw.strip()).startswith("#")]
    if not content:
        raise _Fallback
    header_line = next(i for i, raw in enumerate(lines, 1) if raw.strip() == content[0])
    header = _parse_header(content[0], file, header_line)
    mask_lines, value_lines = content[1::2], content[2::2]
    if len(mask_lines) != len(value_lines):
        raise _Fallback
    bits, nbaps = _bulk_masks(mask_lines)
    numbers, flat = _bulk_values(value_lines, bits.sum(axis=1))
    masks = np.zeros((len(bits), NUM_BAPS), dtype=bool)
    masks[:, :nbaps] = bits
    raw = np.zeros(masks.shape, dtype=np.int64)
    raw[masks] = flat
    return header, nbaps, masks, _hold(raw, masks), numbers, comments


def _read_lines(text: str, file: str, lenient: bool) -> tuple[
        BapHeader, int, np.ndarray, np.ndarray, np.ndarray, list[str], list[Diagnostic]]:
    reader = BapFrameReader(text.splitlines(), file=file, lenient=lenient)
    frames = list(reader)
    assert reader.header is not None  # the reader raises on a file without a header
    masks = np.array([f.mask for f in frames], dtype=bool).reshape(-1, NUM_BAPS)
    values = np.array([f.values for f in frames], dtype=np.int64).reshape(-1, NUM_BAPS)
    numbers = np.array([f.number for f in frames], dtype=np.int64)
    nbaps = reader.nbaps or NUM_STANDARD
    return reader.header, nbaps, masks, values, numbers, reader.comments, reader.diagnostics


def read_bap(path: str | Path, *, lenient: bool = False, unit: str = "standard",
             layout: str = "standard") -> BapClip:
    """Read a `.bap` file into a `BapClip` (standard numbering; values in 1e-5 rad and mm).

    lenient: skip malformed frames (warning with their count) instead of raising ParseError.
    unit:    "standard" (1e-5 rad, mm) or "vreng" (VREng's 3.2 unit: 1e5 = 180 degrees;
             translations /300), converted to standard units.
    layout:  "standard", "vreng-old" (VREng before 2024) or "n2068" (the 1998 draft's
             numbering), renumbered to the standard one.
    """
    _check_options(unit, layout)
    path = path_argument(path, "path")
    # a folder, a FIFO or a device is refused in one line: it would block or never end
    text = _without_bom(read_input(path, what=".bap file").decode("latin-1"))
    file = str(path)
    warnings: list[Diagnostic] = []
    try:
        header, nbaps, masks, values, numbers, comments = _read_bulk(text, file)
    except _Fallback:
        header, nbaps, masks, values, numbers, comments, warnings = _read_lines(
            text, file, lenient)
    if len(numbers) == 0:  # no mask to count: trust the version
        nbaps = NUM_BAPS if header.version == "3.2" else NUM_STANDARD
    if layout != "standard":
        values, masks = _renumber(values, masks, layout, warnings, file)
    if unit == "vreng":
        values = np.rint(values * _VRENG_FACTOR).astype(np.int64)
    warnings += file_warnings(header, masks, numbers, values, comments, unit, layout, file)
    return BapClip(header.version, header.name, header.fps, values, masks, numbers, nbaps,
                   source=file, diagnostics=warnings, declared_frames=header.nframes)


def _renumber(values: np.ndarray, masks: np.ndarray, layout: str,
              warnings: list[Diagnostic], file: str) -> tuple[np.ndarray, np.ndarray]:
    table = LAYOUTS[layout]
    beyond = np.flatnonzero(masks[:, table.size:].any(axis=0)) + table.size + 1
    if len(beyond):
        warnings.append(Diagnostic(
            "bap/layout-dropped", f"layout {layout!r} has {table.size} BAPs; dropped the "
            f"values at positions {_ranges(beyond)}", file))
    return table.convert(values, masks)


def _ranges(numbers: np.ndarray) -> str:
    """[187, 188, 189, 200] -> '187-189, 200'."""
    parts, start = [], None
    for i, n in enumerate(numbers):
        if start is None:
            start = n
        if i + 1 == len(numbers) or numbers[i + 1] != n + 1:
            parts.append(f"{start}" if start == n else f"{start}-{n}")
            start = None
    return ", ".join(parts)
