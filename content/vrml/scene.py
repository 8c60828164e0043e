"""The parsed scene graph: `Scene`, `Node`, `Route`, and the interface declarations of a node."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, NamedTuple

from snhc.content.diagnostics import Diagnostic

if TYPE_CHECKING:
    from snhc.content.vrml.protos import ProtoDef

Loc = tuple[str, int, int]  # file, 1-based line, 1-based column

# Interface access kinds, VRML97's and X3D's words, each mapped to the VRML97 word the node
# model uses (both readers accept either spelling).
ACCESS_KINDS = {
    "field": "field",
    "exposedField": "exposedField",
    "eventIn": "eventIn",
    "eventOut": "eventOut",
    "initializeOnly": "field",
    "inputOutput": "exposedField",
    "inputOnly": "eventIn",
    "outputOnly": "eventOut",
}


class FieldDecl(NamedTuple):
    """One interface entry: kind is field, exposedField, eventIn or eventOut."""

    kind: str
    type: str
    name: str
    default: object = None


@dataclass
class NodeSpec:
    """What a node type accepts: its fields with defaults, its events, its X3D container field."""

    name: str
    fields: dict[str, FieldDecl]
    events: dict[str, FieldDecl]
    container: str = "children"

    def make_fields(self) -> dict[str, object]:
        """A fresh field dict with every default (lists are copied, arrays are read-only)."""
        out = {}
        for name, decl in self.fields.items():
            value = decl.default
            out[name] = list(value) if isinstance(value, list) else value
        return out

    def lookup(self, name: str) -> FieldDecl | None:
        """A field, or an event (eventIn, eventOut, set_x/x_changed of an exposedField)."""
        decl = self.fields.get(name) or self.events.get(name)
        if decl is None:
            base = name[4:] if name.startswith("set_") else name[:-8] if name.endswith(
                "_changed") else None
            decl = self.fields.get(base) if base else None
            if decl is not None and decl.kind != "exposedField":
                decl = None
        return decl


class Node:
    """One node: `fields` holds every field with defaults filled in.

    For a PROTO instance `type` is the PROTO name, `fields` its interface values and `body`
    the instantiated PROTO body (IS resolved; None for an EXTERNPROTO that was not found).
    For an Inline whose file was found, `body` holds that file's root nodes.
    """

    __slots__ = ("type", "fields", "def_name", "loc", "body", "proto")

    def __init__(self, type: str, fields: dict[str, object], def_name: str | None, loc: Loc,
                 body: list[Node] | None = None, proto: ProtoDef | None = None) -> None:
        self.type = type
        self.fields = fields
        self.def_name = def_name
        self.loc = loc
        self.body = body
        self.proto = proto

    def __repr__(self) -> str:
        name = f" DEF {self.def_name}" if self.def_name else ""
        return f"<Node {self.type}{name} at {self.loc[0]}:{self.loc[1]}:{self.loc[2]}>"

    def __getitem__(self, name: str) -> object:
        return self.fields[name]

    def get(self, name: str, default: object = None) -> object:
        return self.fields.get(name, default)

    def children_nodes(self) -> list[Node]:
        """Every node held directly in an SFNode or MFNode field, in field order."""
        out = []
        for value in self.fields.values():
            if isinstance(value, Node):
                out.append(value)
            elif isinstance(value, list) and value and isinstance(value[0], Node):
                out.extend(v for v in value if isinstance(v, Node))
        return out


@dataclass
class Scope:
    """Names visible in a file or a PROTO body (each has its own DEF and PROTO names)."""

    defs: dict[str, Node] = field(default_factory=dict)
    protos: dict[str, ProtoDef] = field(default_factory=dict)
    routes: list[Route] = field(default_factory=list)
    proto: ProtoDef | None = None  # the PROTO whose body this is (for IS)
    opened: list[Node] = field(default_factory=list)  # nodes being read, outermost first
    _open_ids: set[int] = field(default_factory=set)

    def open(self, node: Node) -> None:
        """`node`'s fields are being read: a USE of it now would be inside itself."""
        self.opened.append(node)
        self._open_ids.add(id(node))

    def close(self) -> None:
        self._open_ids.discard(id(self.opened.pop()))

    def encloses(self, node: Node) -> bool:
        """Whether a USE of `node` here would make it its own descendant: a cycle. A Script's
        fields may name the Script or a node around it; they are references, not children."""
        if id(node) not in self._open_ids:
            return False
        for outer in reversed(self.opened):
            if outer.type == "Script":
                return False
            if outer is node:
                return True
        return False


def find_proto(scopes: list[Scope], name: str) -> ProtoDef | None:
    """The PROTO `name` as seen from the innermost scope (inner declarations hide outer)."""
    for scope in reversed(scopes):
        proto = scope.protos.get(name)
        if proto is not None:
            return proto
    return None


@dataclass
class Route:
    """`ROUTE from_node.from_field TO to_node.to_field`, kept as written (never executed)."""

    from_node: str
    from_field: str
    to_node: str
    to_field: str
    loc: Loc


@dataclass
class Scene:
    roots: list[Node]
    protos: dict[str, ProtoDef]
    routes: list[Route]
    diagnostics: list[Diagnostic]  # what the parsers warned about, over the model's files
    file: str
    defs: dict[str, Node] = field(default_factory=dict)  # the file's DEF names
    meta: dict[str, str] = field(default_factory=dict)  # X3D <meta name content>

    def walk(self) -> Iterator[Node]:
        """Every node reachable from the roots once (USE'd nodes are visited once).

        PROTO instances are visited with their interface fields; their bodies are not
        entered (the interface already holds the nodes the body shows). Inline bodies are.
        """
        seen: set[int] = set()
        stack = list(reversed(self.roots))
        while stack:
            node = stack.pop()
            if id(node) in seen:
                continue
            seen.add(id(node))
            yield node
            kids = node.children_nodes()
            if node.type == "Inline" and node.body:
                kids = kids + node.body
            stack.extend(reversed(kids))
