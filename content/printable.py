"""Text from a model or a pack made safe to print and to store.

A header comment or a name may hold terminal escape sequences (`\\x1b]0;...\\x07\\x1b[2J`
retitles and clears the terminal) or, from a BDP file's JSON escapes, a lone surrogate that
no terminal encoding can write. Every character that is not printable is shown as its
Python escape instead, so the text stays readable and nothing reaches the terminal raw.
"""

from __future__ import annotations


def printable(text: str) -> str:
    """`text` with every non-printable character (controls, lone surrogates, unassigned
    code points; not the plain space) replaced by its escape, e.g. `\\x1b` or `\\ud800`."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else _escape(c) for c in text)


def _escape(c: str) -> str:
    code = ord(c)
    if code < 0x100:
        return f"\\x{code:02x}"
    return f"\\u{code:04x}" if code < 0x10000 else f"\\U{code:08x}"
