"""PROTO and EXTERNPROTO definitions and their instantiation.

A PROTO body is parsed once into template nodes whose IS-mapped fields hold `IsRef`
markers. Instantiating clones the template (keeping DEF/USE sharing inside the body),
puts the instance's own field values where the IsRefs were (the very same objects, so an
instance's `children` list *is* the body Transform's `children`), and instantiates nested
PROTO instances of the body afresh from their cloned field values.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

from snhc.content.errors import ParseError
from snhc.content.vrml.scene import FieldDecl, Loc, Node, NodeSpec, Route


class IsRef(NamedTuple):
    """A body field mapped with `IS name` to the PROTO interface field `name`."""

    name: str


@dataclass
class ProtoDef:
    """A PROTO, or an EXTERNPROTO (url set; body None until a local file provides it)."""

    name: str
    spec: NodeSpec  # the interface, with defaults
    body: list[Node] | None
    loc: Loc
    routes: list[Route] = field(default_factory=list)
    url: list[str] | None = None
    source: str | None = None  # for a resolved EXTERNPROTO: the file and name it came from
    size: int | None = field(default=None, repr=False, compare=False)  # see expanded_size


def is_field_target(decl: FieldDecl | None, name: str) -> bool:
    """Whether an IS on body field `name` maps a value, not an event (set_x, x_changed).

    `decl` is None for a field of an unknown node type, whose IS is kept as a value.
    """
    return decl is None or (decl.kind in ("field", "exposedField") and decl.name == name)


# Nodes PROTO instantiation may make in one model (the real models make at most 161): PROTOs
# whose defaults or bodies double at every level stop here in a second or two, long before
# the whole-file node limit (each copied node costs some microseconds and ~300 bytes).
MAX_COPIES = 100_000


class Budget:
    """Counts nodes made (parsed or cloned) so that exponential PROTO nesting stops."""

    def __init__(self, max_nodes: int, max_copies: int = MAX_COPIES) -> None:
        self.max_nodes = max_nodes
        self.max_copies = max_copies
        self.count = 0
        self.copies = 0

    def spend(self, loc: Loc, n: int = 1) -> None:
        self.count += n
        if self.count > self.max_nodes:
            raise ParseError(
                f"more than {self.max_nodes} nodes (max_nodes): input too large",
                loc[0],
                loc[1],
                loc[2],
            )

    def spend_copies(self, loc: Loc, n: int, what: str) -> None:
        """Charge `n` nodes that `what` is about to copy, before any is made."""
        self.copies += n
        try:
            self.spend(loc, n)
        except ParseError as exc:
            raise ParseError(f"{what} makes {n:,} nodes: {exc.message}", *loc) from None
        if self.copies > self.max_copies:
            raise ParseError(f"{what} makes {n:,} nodes: PROTO instances would make more than "
                             f"{self.max_copies:,} nodes (MAX_COPIES)", *loc)


def instantiate(proto: ProtoDef, values: dict[str, object], budget: Budget,
                loc: Loc) -> list[Node] | None:
    """A fresh copy of the PROTO body for an instance at `loc` with these interface values.

    The copy's size, nested PROTO instances included, is known from the templates: it is
    charged to `budget` before anything is copied, so PROTOs that double at every level stop
    at the first instance that would pass the limit instead of after millions of copies.
    """
    if proto.body is None:
        return None
    what = f"an instance of PROTO {proto.name}" if proto.name else "a copy of a field default"
    try:
        budget.spend_copies(loc, expanded_size(proto), what)
        return _build(proto, values)
    except RecursionError:  # thousands of PROTOs, each instancing the one before
        raise ParseError(f"{what} nests PROTO instances too deep to copy", *loc) from None


def expanded_size(proto: ProtoDef) -> int:
    """How many nodes `_build` makes for one instance of `proto` (computed once per PROTO)."""
    if proto.size is None:
        proto.size = _size(proto.body or [])
    return proto.size


def _size(roots: list[Node]) -> int:
    """The nodes `_build` clones from these templates: each distinct node reached through its
    node fields and Inline body once, plus a fresh body for every PROTO instance among them."""
    seen: set[int] = set()
    total = 0
    stack = list(roots)
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        total += 1
        for value in node.fields.values():
            if isinstance(value, Node):
                stack.append(value)
            elif isinstance(value, list) and value and isinstance(value[0], Node):
                stack.extend(v for v in value if isinstance(v, Node))
        if node.proto is not None:
            if node.proto.body is not None:
                total += expanded_size(node.proto)
        elif node.body is not None:
            stack.extend(node.body)
    return total


def _build(proto: ProtoDef, values: dict[str, object]) -> list[Node] | None:
    """The copy itself (its size already charged)."""
    if proto.body is None:
        return None
    memo: dict[int, Node] = {}

    def sub(value: object) -> object:
        if isinstance(value, IsRef):
            return values.get(value.name)
        if isinstance(value, Node):
            return clone(value)
        if isinstance(value, list) and value and isinstance(value[0], Node):
            return [clone(v) for v in value]
        return value

    def clone(node: Node) -> Node:
        done = memo.get(id(node))
        if done is not None:
            return done
        new = memo[id(node)] = Node(node.type, {}, node.def_name, node.loc, None, node.proto)
        new.fields = {k: sub(v) for k, v in node.fields.items()}
        if node.proto is not None:
            new.body = _build(node.proto, new.fields)
        elif node.body is not None:  # an Inline's loaded roots
            new.body = [clone(n) for n in node.body]
        return new

    return [clone(n) for n in proto.body]


def adopt(proto: ProtoDef, found: ProtoDef) -> list[str]:
    """Give an EXTERNPROTO the body and defaults of the PROTO it names; returns mismatches."""
    problems = []
    for fname, decl in proto.spec.fields.items():
        other = found.spec.fields.get(fname)
        if other is None or other.type != decl.type:
            problems.append(
                f"EXTERNPROTO {proto.name}: field {fname!r} does not match "
                f"PROTO {found.name} in {found.loc[0]}"
            )
        else:
            proto.spec.fields[fname] = decl._replace(default=other.default)
    for fname, other in found.spec.fields.items():  # fields the EXTERNPROTO left out
        proto.spec.fields.setdefault(fname, other)
    proto.body = found.body
    proto.routes = found.routes
    proto.source = f"{found.loc[0]}#{found.name}"
    return problems


def fresh_defaults(proto: ProtoDef, values: dict[str, object], budget: Budget) -> None:
    """Give an instance its own copy of node-valued interface defaults it did not set
    (each instance of `field SFNode x Group {}` has its own Group)."""
    for name, decl in proto.spec.fields.items():
        default, value = decl.default, values.get(name)
        if isinstance(default, Node) and value is default:
            values[name] = _copy(default, budget)
        elif isinstance(default, list) and _same_nodes(value, default):
            values[name] = [_copy(n, budget) for n in default]


def _same_nodes(value: object, default: object) -> bool:
    """Whether an MFNode value is still its (non-empty) default list, node for node."""
    if not (isinstance(default, list) and default and isinstance(default[0], Node)):
        return False
    return isinstance(value, list) and len(value) == len(default) and all(
        a is b for a, b in zip(value, default, strict=True))


def _copy(node: Node, budget: Budget) -> Node:
    """A deep copy of a node (a one-node PROTO body with no interface)."""
    holder = ProtoDef("", NodeSpec("", {}, {}), [node], node.loc)
    body = instantiate(holder, {}, budget, node.loc)
    assert body is not None  # the holder has a body
    return body[0]
