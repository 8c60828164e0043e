"""Standard names for the joints, segments and sites a file declares, with the report of
every renaming (`mapped`) and every doubtful name (`diagnostics`)."""

from __future__ import annotations

from snhc.content.diagnostics import Diagnostic
from snhc.content.hanim.nodes import get
from snhc.content.names import (
    STANDARD_SITES,
    segment_joint,
    standard_joint_name,
    standard_segment_name,
)
from snhc.content.vrml.scene import Node


class Namer:
    """Resolves names against content.names; `mapped` holds source name -> standard name."""

    def __init__(self, diagnostics: list[Diagnostic]) -> None:
        self.diagnostics = diagnostics
        self.mapped: dict[str, str] = {}
        self._joint_names: set[str] = set()

    def joint(self, node: Node, index: int) -> tuple[str, str]:
        """The joint's name and the source name it was mapped from ("" when unchanged)."""
        name, source = self._joint(node, index)
        self._joint_names.add(name)
        return name, source

    def _joint(self, node: Node, index: int) -> tuple[str, str]:
        written = str(get(node, "name", "") or "")
        taken = self._joint_names
        for source in (written, node.def_name or ""):
            std = standard_joint_name(source) if source else None
            if std and std not in taken:
                if source != std:
                    self.mapped[source] = std
                    if source == node.def_name and written and written != source:
                        self._warn("hanim/joint-name", f"joint name {written!r} is not "
                                   f"standard; used DEF {node.def_name} → {std}")
                return std, (source if source != std else "")
        raw = written or node.def_name or f"joint{index}"
        if raw in taken:
            raw = f"{raw}_{index}"
            self._warn("hanim/duplicate-joint", f"duplicate joint name {written!r}; renamed "
                       f"{raw!r}")
        else:
            self._warn("hanim/joint-name",
                       f"joint {raw!r} has no standard H-Anim name; kept as written")
        return raw, ""

    def segment(self, node: Node, joint: str | None, index: int) -> str:
        """The segment's name; `joint` is the name of the joint it hangs from, if any."""
        written = str(get(node, "name", "") or "")
        def_std = standard_segment_name(node.def_name) if node.def_name else None
        for source in (written, node.def_name or ""):
            std = standard_segment_name(source) if source else None
            if std:
                if source != std and source != node.def_name:
                    self.mapped[source] = std
                if def_std and written and def_std != std and source == written:
                    self._warn("hanim/segment-name",
                               f"segment DEF {node.def_name} is named {written!r}; "
                               f"the name field is used"
                               + (f" (it hangs from {joint})" if joint is not None else ""))
                expected = segment_joint(std)
                if expected and joint is not None and joint != expected:
                    self._warn("hanim/segment-joint",
                               f"segment {std!r} hangs from {joint!r}; H-Anim puts it under "
                               f"{expected!r} (bound where the file puts it)")
                return std
        raw = written or node.def_name or f"segment{index}"
        self._warn("hanim/segment-name",
                   f"segment {raw!r} has no standard H-Anim name; kept as written")
        return raw

    def _warn(self, code: str, message: str) -> None:
        self.diagnostics.append(Diagnostic(code, message))


def site_name(node: Node) -> str:
    """The standard site name when the written one resolves to it, else as written."""
    written = str(get(node, "name", "") or "") or (node.def_name or "site")
    bare = written[len("hanim_") :] if written.lower().startswith("hanim_") else written
    return bare if bare in STANDARD_SITES else written
