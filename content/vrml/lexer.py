"""Tokens of the VRML97 classic encoding, scanned lazily with positions.

The parser pulls one token at a time; numeric MF fields skip the token stream and take the
whole bracketed run of numbers in one regex match (see `Lexer.number_run`), which is what
makes large meshes fast. Positions are character offsets; `Source.loc` turns them into
1-based (line, column) only when a node or an error needs them.
"""

from __future__ import annotations

import math
import re
from array import array
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

from snhc.content.errors import ParseError

# Whitespace, commas (VRML treats them as whitespace) and comments to end of line, then a
# punctuation mark, a complete string, or a word (identifier, number, keyword): one match.
_TOKEN = re.compile(r"(?:[\s,]++|#[^\n\r]*+)*+"
                    r'([{}\[\]]|"[^"\\]*+(?:\\.[^"\\]*+)*+"|[^\s,#"{}\[\]]++)?', re.S)
# The body of a bracketed numeric list up to the first character that is not part of it.
_NUMBERS = re.compile(r"[^\]#\"{}\[]*+")
_COMMENT = re.compile(r"#[^\n\r]*")

PUNCT = frozenset("{}[]")
# Possessive quantifiers: a failed match must not backtrack through long runs of blanks.
_GAP = r"(?:[\s,]++|#[^\n\r]*+)*+"
_NUMBER = r"([-+]?+(?:\d++(?:\.\d*+)?+|\.\d++)(?:[eE][-+]?+\d++)?+)(?![^\s,#\"{}\[\]])"
_VECTORS = {k: re.compile((_GAP + _NUMBER) * k) for k in (2, 3, 4)}


_BLOCK = 1 << 12  # characters per entry of the line index
_VALUE_START = frozenset('"TF')
_BOOLEANS = frozenset({"TRUE", "FALSE"})
# Values read one token at a time (strings, booleans, lone numbers, pixels, hex integers) that
# one model, its Inline files included, may hold: each costs a Python object and microseconds,
# where a numeric list costs 8 bytes a number. The real models use under 300; 262,144 take a
# second or two.
MAX_ITEMS = 1 << 18


class Items:
    """The count of values read one by one, shared by every `Source` made while one model is
    parsed (an X3D file makes one per attribute, a model may Inline 256 files): see
    `drawing_on`."""

    def __init__(self, limit: int | None = None) -> None:
        self.limit = MAX_ITEMS if limit is None else limit
        self.left = self.limit


_ITEMS: ContextVar[Items | None] = ContextVar("snhc_vrml_items", default=None)


@contextmanager
def drawing_on(items: Items) -> Iterator[Items]:
    """Within this block every new `Source` draws on `items`."""
    token = _ITEMS.set(items)
    try:
        yield items
    finally:
        _ITEMS.reset(token)


class Source:
    """A text with its file name, mapping offsets to 1-based line and column.

    The line index is built on first use and holds two numbers per 4 KiB block of text (the
    lines before the block, the last line start before it), not one per line: a file of
    63 MiB of newlines must not cost a Python int per line. A lookup then counts newlines
    within one block.
    """

    def __init__(self, text: str, filename: str) -> None:
        self.text = text
        self.filename = filename
        self.items = _ITEMS.get() or Items()  # the model's, or its own
        self._lines_before: array | None = None
        self._line_start: array | None = None

    def spend(self, pos: int, n: int = 1) -> None:
        """Count `n` values read one by one; past the budget the file is refused."""
        self.items.left -= n
        if self.items.left < 0:
            raise self.error(f"more than {self.items.limit} values read one by one (strings, "
                             "booleans, lone numbers, hex integers; max_items): input too large",
                             pos)

    def _index(self) -> tuple[array, array]:
        if self._lines_before is None or self._line_start is None:
            text = self.text
            lines, start = array("q", [0]), array("q", [0])
            for block in range(_BLOCK, len(text) + 1, _BLOCK):
                lines.append(lines[-1] + text.count("\n", block - _BLOCK, block))
                start.append(max(start[-1], text.rfind("\n", block - _BLOCK, block) + 1))
            self._lines_before, self._line_start = lines, start
        return self._lines_before, self._line_start

    def loc(self, pos: int) -> tuple[str, int, int]:
        lines, starts = self._index()
        pos = max(0, min(pos, len(self.text)))
        block = pos // _BLOCK
        base = block * _BLOCK
        line = lines[block] + self.text.count("\n", base, pos) + 1
        start = max(starts[block], self.text.rfind("\n", base, pos) + 1)
        return (self.filename, line, pos - start + 1)

    def error(self, message: str, pos: int) -> ParseError:
        _, line, column = self.loc(pos)
        return ParseError(message, self.filename, line, column)


class Lexer:
    """Pull tokens from a `Source`; `peek` looks ahead one token without consuming it."""

    def __init__(self, source: Source, start: int = 0) -> None:
        self.src = source
        self.text = source.text
        self.pos = start  # offset just after the last consumed token
        self._peeked: tuple[str, int] | None = None

    def peek(self) -> tuple[str, int]:
        """The next token and its offset; ("", len) at the end of the text."""
        if self._peeked is None:
            m = _TOKEN.match(self.text, self.pos)
            assert m is not None  # every part of _TOKEN is optional: it always matches
            tok = m.group(1)
            if tok is None:
                end = m.end()
                if end < len(self.text):  # only an unclosed quote stops a token
                    raise self.src.error("unterminated string", end)
                self._peeked = ("", end)
            else:
                self._peeked = (tok, m.start(1))
        return self._peeked

    def next(self) -> tuple[str, int]:
        peeked = self._peeked
        if peeked is None:
            m = _TOKEN.match(self.text, self.pos)
            assert m is not None
            tok = m.group(1)
            if tok is not None:  # the common case, without building a peeked tuple
                self.pos = m.end()
                if tok[0] in _VALUE_START and (tok[0] == '"' or tok in _BOOLEANS):
                    self.src.spend(m.start(1))  # a string or a boolean: a value of its own
                return tok, m.start(1)
            peeked = self.peek()
        self._peeked = None
        tok, pos = peeked
        self.pos = pos + len(tok)
        if tok[:1] == '"' or tok in _BOOLEANS:
            self.src.spend(pos)
        return peeked

    def floats(self, count: int) -> tuple[float, ...] | None:
        """The next `count` tokens as floats if they are all plain decimal numbers, else None
        (nothing consumed: the caller then reads them one by one, for a precise error)."""
        m = _VECTORS[count].match(self.text, self.pos)  # self.pos is before any peeked token
        if m is None:
            return None
        values = tuple(map(float, m.groups()))
        if not math.isfinite(sum(values)):  # 1e999: the slow path reports it
            return None
        self._peeked = None
        self.pos = m.end()
        return values

    def expect(self, want: str, what: str = "") -> int:
        tok, pos = self.next()
        if tok != want:
            raise self.src.error(f"expected '{want}'{what}, found {describe(tok)}", pos)
        return pos

    def word(self, what: str) -> tuple[str, int]:
        """The next token, which must be a word (not punctuation, string or end)."""
        tok, pos = self.next()
        if not tok or tok in PUNCT or tok[0] == '"':
            raise self.src.error(f"expected {what}, found {describe(tok)}", pos)
        return tok, pos

    def number_run(self) -> tuple[str, int, int]:
        """After '[': the raw text of the numbers up to ']' (comments removed), consuming ']'.

        Returns (text, start offset, end offset). Raises if something other than numbers,
        commas, whitespace and comments comes before the ']'.
        """
        self._peeked = None  # a peeked token is re-read as part of the run
        text = self.text
        start = pos = self.pos
        pieces = []
        while True:
            m = _NUMBERS.match(text, pos)  # matches everywhere, if only the empty string
            assert m is not None
            end = m.end()
            pieces.append(text[pos:end])
            if end >= len(text):
                raise self.src.error("unterminated '[' list", start - 1)
            ch = text[end]
            if ch == "]":
                self.pos = end + 1
                return " ".join(pieces), start, end
            if ch == "#":
                comment = _COMMENT.match(text, end)  # text[end] is '#'
                assert comment is not None
                pos = comment.end()
                continue
            raise self.src.error(f"expected a number or ']', found {describe(ch)}", end)


def describe(tok: str) -> str:
    """A token as shown in an error message."""
    if not tok:
        return "end of file"
    if len(tok) > 40:
        tok = tok[:37] + "..."
    return repr(tok)
