"""What a reader found: one `Diagnostic` per problem or note, typed, located where it can be.

Readers never print and never warn: they return their diagnostics with what they read
(`LoadedBody.diagnostics`, `BapClip.diagnostics`, `Conversion.diagnostics`, `Scene.diagnostics`),
and a `ParseError` carries the one that stopped them. `str(d)` is the one line a person reads,
`file:line:column: message` with the parts that are known; the `snhc` command prints it as
`warning: ...` (or `note: ...`) and `-q` silences it. `code` names the kind of problem
(`area/what`, listed in docs/api.md) so that a caller can pick or drop kinds without matching
the text.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

Severity = Literal["warning", "note"]


@dataclass(frozen=True)
class Diagnostic:
    """One finding: `code` (e.g. "bap/header-count"), `message`, and where (file, 1-based line
    and column, 0 when unknown). A "note" says what was done (the BVH mapping), not a problem."""

    code: str
    message: str
    file: str = ""
    line: int = 0
    column: int = 0
    severity: Severity = "warning"

    @property
    def where(self) -> str:
        """`file:line:column` with the parts that are known ("" when none is)."""
        if not self.line:
            return self.file
        place = f"{self.file}:{self.line}" if self.file else f"line {self.line}"
        return place + (f":{self.column}" if self.column else "")

    def __str__(self) -> str:
        where = self.where
        return f"{where}: {self.message}" if where else self.message

    def prefixed(self, text: str) -> Diagnostic:
        """The same finding with `text` before its message ("segment 'l_hand': ...")."""
        return Diagnostic(self.code, f"{text}{self.message}", self.file, self.line, self.column,
                          self.severity)
