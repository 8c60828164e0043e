"""VRML97 / X3D field types: their Python values, defaults, and parsing from tokens or text.

Values (see docs/vrml-parser.md): SFBool→bool, SFInt32→int, SFFloat/SFTime/SFDouble→float,
SFVec2f/SFVec3f/SFColor/SFRotation (and X3D's double and RGBA variants)→tuple of floats,
SFString→str, SFImage→`Image`, MFInt32/MFFloat/MFTime→1-D ndarray, vector MF types→(N, k)
float64 ndarray, MFString→list[str], MFBool→list[bool], MFImage→list[Image].
SFNode/MFNode values are parsed by the parser, which knows about nodes.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from snhc.content.errors import ParseError
from snhc.content.vrml.lexer import Lexer, Source, describe

Warn = Callable[[str, int], None]

# Number of floats in one value of each vector type.
VECTOR_SIZE = {
    "SFVec2f": 2, "SFVec3f": 3, "SFColor": 3, "SFRotation": 4,
    "SFVec2d": 2, "SFVec3d": 3, "SFColorRGBA": 4, "SFVec4f": 4, "SFVec4d": 4,
}
SCALAR_FLOAT = frozenset({"SFFloat", "SFTime", "SFDouble"})
NODE_TYPES = frozenset({"SFNode", "MFNode"})
FIELD_TYPES = frozenset(
    {"SFBool", "SFInt32", "SFString", "SFImage", "SFNode"}
    | SCALAR_FLOAT
    | set(VECTOR_SIZE)
    | {"M" + t[1:] for t in SCALAR_FLOAT | set(VECTOR_SIZE)}
    | {"MFBool", "MFInt32", "MFString", "MFImage", "MFNode"}
)

_UNESCAPE = re.compile(r"\\(.)", re.S)
_DECIMAL = re.compile(r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?")
_NONBLANK = re.compile(r"\S")
_BLANK = re.compile(r"\s")
# Decimal or hexadecimal integers separated by blanks (possessive: no backtracking).
_INTEGERS = re.compile(r"(?:\s*+[-+]?+(?:0[xX][0-9A-Fa-f]++|\d++)(?!\S))*+\s*+")
_BOOLS = {"TRUE": True, "FALSE": False, "true": True, "false": False}


class Image(NamedTuple):
    """An SFImage: `pixels` holds width*height ints, each packing `components` bytes."""

    width: int
    height: int
    components: int
    pixels: np.ndarray


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False  # defaults are shared between nodes: nobody may change them
    return a


def is_mf(ftype: str) -> bool:
    return ftype.startswith("MF")


def value_width(ftype: str) -> int:
    """How many numbers make one value of a numeric MF type."""
    return VECTOR_SIZE.get("S" + ftype[1:], 1)


def default_value(ftype: str) -> object:
    """The value of a field of this type that was declared without a value."""
    if ftype in ("MFNode", "MFString", "MFBool", "MFImage"):
        return []
    if ftype == "SFNode":
        return None
    if ftype == "SFBool":
        return False
    if ftype == "SFInt32":
        return 0
    if ftype in SCALAR_FLOAT:
        return 0.0
    if ftype == "SFString":
        return ""
    if ftype == "SFImage":
        return Image(0, 0, 0, _frozen(np.zeros(0, np.int64)))
    if ftype == "MFInt32":
        return _frozen(np.zeros(0, np.int64))
    if ftype in ("MFFloat", "MFTime", "MFDouble"):
        return _frozen(np.zeros(0))
    size = VECTOR_SIZE["S" + ftype[1:]]
    if ftype.startswith("SF"):
        return (0.0, 0.0, 1.0, 0.0) if ftype == "SFRotation" else (0.0,) * size
    return _frozen(np.zeros((0, size)))


def parse_value(lex: Lexer, ftype: str, warn: Warn) -> object:
    """Parse one field value of a non-node type from the token stream."""
    if ftype.startswith("SF"):
        return _parse_sf(lex, ftype)
    tok, pos = lex.peek()
    if ftype in ("MFString", "MFBool", "MFImage"):
        sf = "SF" + ftype[2:]
        if tok != "[":
            return [_parse_sf(lex, sf)]
        lex.next()
        values = []
        while lex.peek()[0] != "]":
            if not lex.peek()[0]:
                raise lex.src.error("unterminated '[' list", pos)
            values.append(_parse_sf(lex, sf))
        lex.next()
        return values
    width = value_width(ftype)
    integer = ftype == "MFInt32"
    if tok == "[":
        lex.next()
        run, start, end = lex.number_run()
    else:  # a single value without brackets
        start = pos
        for _ in range(width):
            lex.word("a number")
        end = lex.pos
        run = lex.text[start:end]
    return shape_numbers(to_numbers(run, lex.src, start, end, integer), width, ftype, start, warn)


def shape_numbers(flat: np.ndarray, width: int, ftype: str, pos: int, warn: Warn) -> np.ndarray:
    """Reshape a flat run of numbers to (N, width), dropping an incomplete last value."""
    if width == 1:
        return flat
    extra = flat.size % width
    if extra:
        warn(f"{ftype} has {flat.size} numbers, not a multiple of {width}: last {extra} dropped",
             pos)
        flat = flat[: flat.size - extra]
    return flat.reshape(-1, width)


def to_numbers(run: str, src: Source, start: int, end: int, integer: bool) -> np.ndarray:
    """Convert a run of numbers in bulk; on failure, find the bad token for the error.

    Memory stays at the array's 8 bytes a number: the run is parsed by numpy in place, or
    (hexadecimal integers) a megabyte at a time, never as one Python object per number.
    """
    dtype = np.int64 if integer else np.float64
    text = run.replace(",", " ")
    if _NONBLANK.search(text) is None:
        return np.zeros(0, dtype)
    if "x" not in text and "X" not in text:
        values = _bulk(text, dtype)
        if values is not None:
            return values
    if integer:  # hexadecimal integers are legal VRML: converted chunk by chunk, and
        parts = []  # counted as values read one by one (each is a Python int for a while)
        for chunk in _chunks(text):
            src.spend(start, chunk.count("x") + chunk.count("X"))
            part = _ints(chunk)
            if part is None:
                break
            parts.append(part)
        else:
            return np.concatenate(parts)
    raise _first_bad(src, start, end, integer)


def _bulk(text: str, dtype: type) -> np.ndarray | None:
    """The numbers of `text` parsed by numpy, or None if one is not a plain finite decimal
    (numpy takes "nan" and "inf", and clamps an integer that overflows)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # fromstring warns (not raises) on a bad token
        try:
            values: np.ndarray = np.fromstring(text, dtype=dtype, sep=" ")
        except (ValueError, DeprecationWarning):
            return None
    if dtype is np.float64:
        return values if np.isfinite(values).all() else None
    info = np.iinfo(np.int64)
    return None if ((values == info.max) | (values == info.min)).any() else values


def _chunks(text: str, size: int = 1 << 20):
    """`text` in pieces of about `size` characters, cut at blanks."""
    i = 0
    while i < len(text):
        m = _BLANK.search(text, min(len(text), i + size))
        j = m.start() if m else len(text)
        yield text[i:j]
        i = j


def _ints(chunk: str) -> np.ndarray | None:
    """The decimal and hexadecimal integers of `chunk`, or None if one is something else."""
    if _INTEGERS.fullmatch(chunk) is None:
        return None
    try:
        return np.array([int(t, 16 if "x" in t or "X" in t else 10) for t in chunk.split()],
                        dtype=np.int64)
    except (ValueError, OverflowError):  # out of the int64 range
        return None


def _first_bad(src: Source, start: int, end: int, integer: bool) -> ParseError:
    """The error at the first token of the run that is not a number of the right kind."""
    check = _int_value if integer else _float_value
    for m in re.finditer(r"#[^\n\r]*|[^\s,#]+", src.text[start:end]):
        tok = m.group()
        if tok[0] != "#":
            check(tok, src, start + m.start())
    return src.error("malformed numbers", start)  # pragma: no cover - the scan raises


def parse_int(tok: str, src: Source, pos: int) -> int:
    src.spend(pos)
    return _int_value(tok, src, pos)


def _int_value(tok: str, src: Source, pos: int) -> int:
    digits = tok.lower().lstrip("+-")
    try:
        if digits.startswith("0x"):  # VRML allows hexadecimal integers
            value = -int(digits[2:], 16) if tok.startswith("-") else int(digits[2:], 16)
        else:
            value = int(tok, 10)
    except ValueError:
        raise src.error(f"expected an integer, found {describe(tok)}", pos) from None
    if not -(1 << 63) <= value < (1 << 63):
        raise src.error(f"integer out of range: {describe(tok)}", pos)
    return value


def parse_float(tok: str, src: Source, pos: int) -> float:
    src.spend(pos)
    return _float_value(tok, src, pos)


def _float_value(tok: str, src: Source, pos: int) -> float:
    # VRML numbers are decimals: Python's float() also takes "nan", "inf" and "infinity".
    if not _DECIMAL.fullmatch(tok):
        raise src.error(f"expected a number, found {describe(tok)}", pos)
    value = float(tok)
    if not math.isfinite(value):
        raise src.error(f"number out of range: {describe(tok)}", pos)
    return value


def unquote(tok: str) -> str:
    return _UNESCAPE.sub(r"\1", tok[1:-1])


def _sf_string(lex: Lexer) -> str:
    tok, pos = lex.next()
    if not tok.startswith('"'):
        raise lex.src.error(f"expected a quoted string, found {describe(tok)}", pos)
    return unquote(tok)


def _sf_bool(lex: Lexer) -> bool:
    tok, pos = lex.next()
    if tok not in _BOOLS:
        raise lex.src.error(f"expected TRUE or FALSE, found {describe(tok)}", pos)
    return _BOOLS[tok]


def _sf_int(lex: Lexer) -> int:
    tok, pos = lex.word("an integer")
    return parse_int(tok, lex.src, pos)


def _sf_float(lex: Lexer) -> float:
    tok, pos = lex.word("a number")
    return parse_float(tok, lex.src, pos)


def _vector_reader(size: int) -> Callable[[Lexer], tuple[float, ...]]:
    def read(lex: Lexer) -> tuple[float, ...]:
        fast = lex.floats(size)  # one regex match for the whole vector
        if fast is not None:
            return fast
        return tuple(_sf_float(lex) for _ in range(size))  # slow path: a precise error

    return read


def _parse_sf(lex: Lexer, ftype: str) -> object:
    reader = _SF_READERS.get(ftype)
    if reader is None:
        raise lex.src.error(f"field type {ftype} has no value syntax here", lex.peek()[1])
    return reader(lex)


_MAX_IMAGE_PIXELS = 1 << 24


def _parse_image(lex: Lexer) -> Image:
    dims = []
    for what in ("width", "height", "components"):
        tok, pos = lex.word(f"the image {what}")
        dims.append(parse_int(tok, lex.src, pos))
    width, height, comps = dims
    if width < 0 or height < 0 or not 0 <= comps <= 4 or width * height > _MAX_IMAGE_PIXELS:
        raise lex.src.error(f"bad SFImage size {width} x {height} x {comps}", pos)
    pixels = []
    for _ in range(width * height):
        tok, pos = lex.word("a pixel value")
        pixels.append(parse_int(tok, lex.src, pos))
    return Image(width, height, comps, np.array(pixels, dtype=np.int64))


_SF_READERS: dict[str, Callable[[Lexer], object]] = {
    "SFString": _sf_string, "SFBool": _sf_bool, "SFInt32": _sf_int, "SFImage": _parse_image,
    **{t: _sf_float for t in SCALAR_FLOAT},
    **{t: _vector_reader(k) for t, k in VECTOR_SIZE.items()},
}


def parse_text(text: str, ftype: str, src_name: str, warn: Warn) -> object:
    """Parse a value written as free text (X3D attributes, node-spec defaults).

    MF values may come without brackets and hold any number of values.
    """
    if ftype == "SFString":
        return text
    src = Source(text, src_name)
    lex = Lexer(src)
    if ftype in ("MFString", "MFBool", "MFImage"):
        if ftype == "MFString" and '"' not in text:  # X3D files sometimes omit the quotes
            body = text.strip()
            return [] if body in ("", "[]") else [body]
        if lex.peek()[0] == "[":
            bracketed = parse_value(lex, ftype, warn)
            _expect_end(lex, ftype)
            return bracketed
        values: list[object] = []
        while lex.peek()[0]:
            values.append(_parse_sf(lex, "SF" + ftype[2:]))
        _expect_end(lex, ftype)
        return values
    if is_mf(ftype):
        width = value_width(ftype)
        start, end = 0, len(text)
        body = text.strip()
        if body.startswith("[") and body.endswith("]"):
            start, end = text.index("[") + 1, text.rindex("]")
        flat = to_numbers(text[start:end], src, start, end, ftype == "MFInt32")
        return shape_numbers(flat, width, ftype, 0, warn)
    value = _parse_sf(lex, ftype)
    _expect_end(lex, ftype)
    return value


def _expect_end(lex: Lexer, ftype: str) -> None:
    tok, pos = lex.peek()
    if tok:
        raise lex.src.error(f"unexpected {describe(tok)} after the {ftype} value", pos)
