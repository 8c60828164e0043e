"""Recursive-descent parser of the VRML97 classic encoding (ISO/IEC 14772-1 Annex A grammar).

The parser is lenient where real files are sloppy (unknown nodes and fields, USE of an
undefined name, ROUTEs inside MFNode lists: a warning each) and strict where the text
cannot be understood (a ParseError at file:line:column). External files (Inline,
EXTERNPROTO) are fetched through the `Resolver` given by the loader.
"""

from __future__ import annotations

import re
from typing import Protocol

from snhc.content.diagnostics import Diagnostic
from snhc.content.vrml import fields as F
from snhc.content.vrml.lexer import PUNCT, Lexer, Source, describe
from snhc.content.vrml.nodes import vrml97_specs
from snhc.content.vrml.protos import (
    Budget,
    IsRef,
    ProtoDef,
    adopt,
    fresh_defaults,
    instantiate,
    is_field_target,
)
from snhc.content.vrml.scene import (
    ACCESS_KINDS,
    FieldDecl,
    Loc,
    Node,
    NodeSpec,
    Route,
    Scene,
    Scope,
    find_proto,
)

_HEADER = re.compile(r"#(VRML|X3D) V(\d+\.\d+) (\S+)")
_X3D_STATEMENTS = {"PROFILE": 1, "COMPONENT": 1, "META": 2, "UNIT": 3}


class Resolver(Protocol):
    """What the parser needs from the loader to fetch local external files."""

    def inline(self, urls: list[str], loc: Loc) -> list[Node] | None: ...

    def extern_proto(self, urls: list[str], loc: Loc) -> ProtoDef | None: ...


class Parser:
    def __init__(
        self,
        source: Source,
        resolver: Resolver | None,
        budget: Budget,
        diagnostics: list[Diagnostic],
        max_depth: int,
    ) -> None:
        self.src = source
        self.lex = Lexer(source)
        self.resolver = resolver
        self.budget = budget
        self.diagnostics = diagnostics
        self.max_depth = max_depth
        self.depth = 0
        self.scopes = [Scope()]
        self.specs = vrml97_specs()
        self.x3d_classic = False  # '#X3D' header: PROFILE, COMPONENT, META, UNIT are skipped

    # -- entry point -------------------------------------------------------------------

    def parse(self) -> Scene:
        self._check_header()
        roots = self._statements(end="")
        top = self.scopes[0]
        return Scene(roots, top.protos, top.routes, self.diagnostics, self.src.filename,
                     top.defs)

    def _check_header(self) -> None:
        text = self.src.text
        m = _HEADER.match(text)
        if m is None:
            raise self.src.error("not a VRML97 file: the first line must be '#VRML V2.0 utf8'", 0)
        kind, version, encoding = m.groups()
        if kind == "VRML" and version != "2.0":
            raise self.src.error(f"VRML {version} is not supported (only VRML97, V2.0)", 0)
        if encoding != "utf8":
            raise self.src.error(f"unsupported encoding {encoding!r} (only utf8)", m.start(3))
        self.x3d_classic = kind == "X3D"
        if kind == "X3D":
            self.warn("X3D classic encoding: read with the VRML97 grammar", 0,
                      "vrml/x3d-classic")

    def warn(self, message: str, pos: int, code: str = "vrml/field-values") -> None:
        """A warning at text offset `pos` (the default code: a field's values, the one kind
        `fields` reports through this as its callback)."""
        _, line, col = self.src.loc(pos)
        self.diagnostics.append(Diagnostic(code, message, self.src.filename, line, col))

    # -- statements --------------------------------------------------------------------

    def _statements(self, end: str) -> list[Node]:
        """Statements up to `end` ("" = end of file, "]" or "}"), which is not consumed."""
        nodes: list[Node] = []
        lex = self.lex
        while True:
            tok, pos = lex.peek()
            if tok == end:
                return nodes
            if not tok:
                raise self.src.error(f"unexpected end of file: missing '{end}'", pos)
            node = self._statement()
            if node is not None:
                nodes.append(node)

    def _statement(self) -> Node | None:
        """A node statement (returns the node), or PROTO/EXTERNPROTO/ROUTE (returns None)."""
        tok, pos = self.lex.peek()
        if tok == "PROTO":
            self._proto()
        elif tok == "EXTERNPROTO":
            self._externproto()
        elif tok == "ROUTE":
            self._route()
        elif tok in _X3D_STATEMENTS and self.x3d_classic:
            self.lex.next()
            for _ in range(_X3D_STATEMENTS[tok]):
                self.lex.next()
        else:
            return self._node_statement()
        return None

    def _node_statement(self) -> Node | None:
        lex = self.lex
        tok, pos = lex.peek()
        if tok == "DEF":
            lex.next()
            name, _ = lex.word("a name after DEF")
            node = self._node(name)
            self.scopes[-1].defs[name] = node
            return node
        if tok == "USE":
            lex.next()
            name, npos = lex.word("a name after USE")
            scope = self.scopes[-1]
            used = scope.defs.get(name)
            if used is None:
                self.warn(f"USE of undefined name {name!r} (ignored)", npos, "vrml/undefined-use")
            elif scope.encloses(used):
                raise self.src.error(f"USE {name} inside the {used.type} it names (DEF at line "
                                     f"{used.loc[1]}): a cycle", npos)
            return used
        if tok == "NULL":
            lex.next()
            return None
        return self._node(None)

    def _route(self) -> None:
        lex = self.lex
        _, pos = lex.next()
        src, spos = lex.word("'node.eventOut' after ROUTE")
        lex.expect("TO", " in ROUTE")
        dst, dpos = lex.word("'node.eventIn' after TO")
        parts: list[str] = []
        for text, p in ((src, spos), (dst, dpos)):
            node, dot, event = text.partition(".")
            if not dot or not node or not event:
                raise self.src.error(f"expected 'node.event' in ROUTE, found {describe(text)}", p)
            if node not in self.scopes[-1].defs:
                self.warn(f"ROUTE names {node!r}, which is not DEFined", p, "vrml/route")
            parts += [node, event]
        from_node, from_field, to_node, to_field = parts
        self.scopes[-1].routes.append(
            Route(from_node, from_field, to_node, to_field, self.src.loc(pos)))

    # -- nodes -------------------------------------------------------------------------

    def _node(self, def_name: str | None) -> Node:
        lex = self.lex
        type_name, pos = lex.word("a node type")
        if not type_name[0].isalpha() and type_name[0] != "_":
            raise self.src.error(f"expected a node, found {describe(type_name)}", pos)
        loc = self.src.loc(pos)
        self.depth += 1
        if self.depth > self.max_depth:
            raise self.src.error(f"nodes nested deeper than {self.max_depth} (max_depth)", pos)
        self.budget.spend(loc)
        tok, tpos = lex.next()
        if tok != "{":
            raise self.src.error(f"expected '{{' after {type_name}, found {describe(tok)}", tpos)
        proto = find_proto(self.scopes, type_name)
        spec = proto.spec if proto else self.specs.get(type_name)
        if spec is None:
            self.warn(f"unknown node type {type_name!r}: fields kept as parsed", pos,
                      "vrml/unknown-node")
            spec = NodeSpec(type_name, {}, {})
        elif type_name == "Script":
            spec = NodeSpec("Script", dict(spec.fields), dict(spec.events))
        node = Node(type_name, spec.make_fields(), def_name, loc, None, proto)
        scope = self.scopes[-1]
        if def_name is not None:  # visible to USE inside its own fields (e.g. Script)
            scope.defs[def_name] = node
        scope.open(node)
        self._node_body(node, spec, known=type_name in self.specs or proto is not None)
        tok, end = lex.next()
        if tok != "}":
            raise self.src.error(f"expected '}}' to close {type_name}, found {describe(tok)}",
                                 end)
        scope.close()
        self.depth -= 1
        if proto is not None and len(self.scopes) == 1:
            # Inside a PROTO body instances stay templates: they are built at clone time.
            fresh_defaults(proto, node.fields, self.budget)
            node.body = instantiate(proto, node.fields, self.budget, loc)
        elif type_name == "Inline" and self.resolver is not None and len(self.scopes) == 1:
            node.body = self.resolver.inline(_strings(node.fields["url"]), loc)
        return node

    def _node_body(self, node: Node, spec: NodeSpec, known: bool) -> None:
        lex = self.lex
        while True:
            tok, pos = lex.peek()
            if tok == "}" or not tok:
                return
            if tok in ("PROTO", "EXTERNPROTO", "ROUTE"):
                self._statement()
                continue
            name, pos = lex.next()
            if name in PUNCT or name[0] == '"':
                raise self.src.error(f"expected a field name in {node.type}, found "
                                     f"{describe(name)}", pos)
            if node.type == "Script" and name in ACCESS_KINDS:
                self._script_decl(node, spec, name, pos)
                continue
            decl = spec.lookup(name)
            if lex.peek()[0] == "IS":
                self._is(node, name, decl, pos, known)
            elif decl is None or decl.kind not in ("field", "exposedField"):
                value = self._any_value()  # its type is unknown: guessed from the syntax
                if not known:
                    node.fields[name] = value
                elif decl is None:
                    self.warn(f"unknown field {name!r} in {node.type} (ignored)", pos,
                              "vrml/unknown-field")
                else:
                    self.warn(f"event {name!r} of {node.type} given a value (ignored)", pos,
                              "vrml/event-value")
            else:
                node.fields[name] = self._value(decl.type)

    def _is(self, node: Node, name: str, decl: FieldDecl | None, pos: int, known: bool) -> None:
        self.lex.next()
        target, tpos = self.lex.word("an interface name after IS")
        proto = self.scopes[-1].proto
        if proto is None:
            raise self.src.error("IS outside a PROTO body", tpos)
        iface = proto.spec.lookup(target)
        if iface is None:
            self.warn(f"IS {target!r}: no such field in PROTO {proto.name}", tpos, "vrml/is")
            return
        if decl is None:
            if known:
                self.warn(f"unknown field {name!r} in {node.type} (IS ignored)", pos,
                          "vrml/unknown-field")
                return
        elif decl.type != iface.type:
            self.warn(f"IS {target!r}: {iface.type} mapped to {decl.type} {name!r}", tpos,
                      "vrml/is")
            return
        if iface.kind in ("field", "exposedField") and is_field_target(decl, name):
            node.fields[name] = IsRef(target)

    def _script_decl(self, node: Node, spec: NodeSpec, kind: str, pos: int) -> None:
        decl = self._interface_decl(
            kind, with_value=kind not in ("eventIn", "eventOut", "inputOnly", "outputOnly")
        )
        if decl.kind in ("field", "exposedField"):
            spec.fields[decl.name] = decl
        else:
            spec.events[decl.name] = decl
        if self.lex.peek()[0] == "IS":
            self._is(node, decl.name, decl, pos, True)
        elif decl.kind in ("field", "exposedField"):
            node.fields[decl.name] = decl.default

    # -- field values ------------------------------------------------------------------

    def _value(self, ftype: str) -> object:
        if ftype == "SFNode":
            tok, pos = self.lex.peek()
            if tok in PUNCT or tok.startswith('"'):
                raise self.src.error(f"expected a node or NULL, found {describe(tok)}", pos)
            return self._node_statement()
        if ftype == "MFNode":
            return self._mfnode()
        return F.parse_value(self.lex, ftype, self.warn)

    def _mfnode(self) -> list[Node]:
        lex = self.lex
        tok, pos = lex.peek()
        if tok != "[":
            node = self._value("SFNode")
            return [node] if isinstance(node, Node) else []
        lex.next()
        nodes = self._statements(end="]")
        lex.next()
        return nodes

    def _any_value(self) -> object:
        """A value of unknown type: guess it from its syntax (for unknown nodes and fields)."""
        lex = self.lex
        tok, pos = lex.peek()
        if tok == "[":
            lex.next()
            first, _ = lex.peek()
            if first == "]":
                lex.next()
                return []
            if first.startswith('"'):
                return self._finish_list(lambda: F.unquote(lex.next()[0]), '"')
            if first in ("TRUE", "FALSE"):
                return self._finish_list(lambda: lex.next()[0] == "TRUE", "TF")
            if first and first[0] in "+-.0123456789":
                run, start, end = lex.number_run()
                return F.to_numbers(run, self.src, start, end, integer=False)
            nodes = self._statements(end="]")
            lex.next()
            return nodes
        if tok.startswith('"'):
            lex.next()
            return F.unquote(tok)
        if tok in ("TRUE", "FALSE"):
            lex.next()
            return tok == "TRUE"
        if tok and tok[0] in "+-.0123456789":
            numbers = []
            while tok and tok[0] in "+-.0123456789":
                lex.next()
                numbers.append(F.parse_float(tok, self.src, pos))
                tok, pos = lex.peek()
            return numbers[0] if len(numbers) == 1 else tuple(numbers)
        if not tok or tok in PUNCT:
            raise self.src.error(f"expected a field value, found {describe(tok)}", pos)
        return self._node_statement()

    def _finish_list(self, item, starts: str) -> list:
        lex = self.lex
        out: list[object] = []
        while True:
            tok, pos = lex.peek()
            if tok == "]":
                lex.next()
                return out
            if not tok or tok[0] not in starts:
                raise self.src.error(f"unexpected {describe(tok)} in a list", pos)
            out.append(item())

    # -- PROTO, EXTERNPROTO ------------------------------------------------------------

    def _interface_decl(self, kind: str, with_value: bool) -> FieldDecl:
        lex = self.lex
        ftype, tpos = lex.word("a field type")
        if ftype not in F.FIELD_TYPES:
            raise self.src.error(f"unknown field type {describe(ftype)}", tpos)
        name, _ = lex.word("a field name")
        kind = ACCESS_KINDS[kind]
        value = F.default_value(ftype)
        if with_value and lex.peek()[0] != "IS":
            value = self._value(ftype)
        return FieldDecl(kind, ftype, name, value)

    def _interface(self, with_values: bool) -> tuple[dict, dict]:
        lex = self.lex
        lex.expect("[", " to open the PROTO interface")
        fields: dict[str, FieldDecl] = {}
        events: dict[str, FieldDecl] = {}
        while True:
            kind, pos = lex.next()
            if kind == "]":
                return fields, events
            if kind not in ACCESS_KINDS:
                raise self.src.error(
                    f"expected field, exposedField, eventIn, eventOut or ']',"
                    f" found {describe(kind)}",
                    pos,
                )
            value_kind = ACCESS_KINDS[kind] in ("field", "exposedField")
            decl = self._interface_decl(kind, with_value=with_values and value_kind)
            (fields if value_kind else events)[decl.name] = decl

    def _proto(self) -> None:
        lex = self.lex
        _, pos = lex.next()
        name, _ = lex.word("a PROTO name")
        fields, events = self._interface(with_values=True)
        proto = ProtoDef(name, NodeSpec(name, fields, events), None, self.src.loc(pos))
        lex.expect("{", " to open the PROTO body")
        self.scopes.append(Scope(proto=proto))
        try:
            body = self._statements(end="}")
        finally:
            scope = self.scopes.pop()
        lex.next()
        if not body:
            self.warn(f"PROTO {name} has an empty body", pos, "vrml/empty-proto")
        proto.body = body
        proto.routes = scope.routes
        self.scopes[-1].protos[name] = proto

    def _externproto(self) -> None:
        lex = self.lex
        _, pos = lex.next()
        name, _ = lex.word("an EXTERNPROTO name")
        fields, events = self._interface(with_values=False)
        urls = _strings(F.parse_value(lex, "MFString", self.warn))
        loc = self.src.loc(pos)
        proto = ProtoDef(name, NodeSpec(name, fields, events), None, loc, url=urls)
        found = self._resolve_extern(name, urls, loc)
        if found is not None:
            for problem in adopt(proto, found):
                self.warn(problem, pos, "vrml/externproto")
        self.scopes[-1].protos[name] = proto

    def _resolve_extern(self, name: str, urls: list[str], loc: Loc) -> ProtoDef | None:
        local = [u for u in urls if u.startswith("#")]
        for url in local:  # "#Name": a PROTO of this very file
            found = find_proto(self.scopes, url[1:])
            if found is not None:
                return found
        if self.resolver is None:
            self.warn(f"EXTERNPROTO {name}: no folder to look in; instances have no body",
                      self.lex.pos, "vrml/externproto")
            return None
        return self.resolver.extern_proto([u for u in urls if not u.startswith("#")], loc)


def _strings(value: object) -> list[str]:
    """An MFString value (a list of str) as the list it is."""
    return [str(v) for v in value] if isinstance(value, list) else []
