"""The size of an X3D text after its internal entities are expanded, checked before parsing.

The loader's `max_bytes` limit applies to what the parser would read. An X3D file may declare
entities (`<!ENTITY e "...">`) and refer to them many times; expat's own guard allows an
expansion of 100 times the input once that input is large, so a small gzip holding a huge
comment plus a few thousand references expands to gigabytes inside one attribute value
before any handler of ours runs. The bound here is computed from the declarations and a
count of the references in the text, without expanding anything, as soon as the document
type declaration ends (the parser is fed the X3D text once: a second pass over a huge
comment would double the time).
"""

from __future__ import annotations

from collections.abc import Callable

from snhc.content.errors import ParseError

Loc = tuple[str, int, int]

MAX_ENTITIES = 64  # X3D models declare none or a handful


class EntityGuard:
    """Expat handlers that record the entity declarations and, at the end of the document
    type declaration (before any element is read), refuse a text whose expansion would be
    over `max_bytes` characters."""

    def __init__(self, text: str, max_bytes: int, where: Callable[[], Loc],
                 byte_index: Callable[[], int]) -> None:
        self.text = text
        self.max_bytes = max_bytes
        self.where = where  # the parser's current file, line and column
        self.byte_index = byte_index  # the parser's offset in the UTF-8 text
        self.entities: dict[str, str] = {}

    def declare(self, name: str, is_parameter: int, value: str | None, *_rest: object) -> None:
        if not is_parameter and value is not None:  # an internal general entity
            self.entities[name] = value
            if len(self.entities) > MAX_ENTITIES:
                raise self._error(f"more than {MAX_ENTITIES} entity declarations")

    def check(self) -> None:
        total = self.expanded_size()
        if total > self.max_bytes:
            raise self._error(f"text is about {total} characters once its entities are "
                              f"expanded, over the {self.max_bytes} limit (max_bytes)")

    def expanded_size(self) -> int:
        """An upper bound on the characters the parser sees once every entity is expanded:
        each reference in the text counted at its entity's fully expanded length."""
        entities, sizes = self.entities, {}

        def size(name: str, depth: int = 0) -> int:
            if name not in sizes:
                if depth > MAX_ENTITIES:  # a cycle: expat refuses it when it expands one
                    return 0
                value = entities[name]
                sizes[name] = len(value) + sum(
                    value.count(f"&{other};") * (size(other, depth + 1) - len(other) - 2)
                    for other in entities
                )
            return sizes[name]

        body = self._after_doctype()  # references in the declarations are counted above
        grown = (body.count(f"&{n};") * max(0, size(n) - len(n) - 2) for n in entities)
        return len(self.text) + sum(grown)

    def _after_doctype(self) -> str:
        offset = self.byte_index()
        if not self.text.isascii():  # expat counts UTF-8 bytes, a str counts characters
            offset = len(self.text.encode("utf-8")[:offset].decode("utf-8", "ignore"))
        return self.text[offset:]

    def _error(self, message: str) -> ParseError:
        return ParseError(message, *self.where())
