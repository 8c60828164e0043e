"""X3D XML encoding (ISO/IEC 19776-1) read into the same Node/field model as VRML97.

Elements are nodes, attributes are field values in VRML syntax (SFString raw), and a child
node goes into its parent's field named by its `containerField` attribute, or by the
default container of its type (`children`, `geometry`, `coord`, ...). DEF/USE,
ProtoDeclare/ExternProtoDeclare/ProtoInstance (with fieldValue and IS/connect), Script
fields and ROUTEs are supported. HAnim nodes keep their X3D names (HAnimJoint, ...).
Expat gives element positions; it never fetches external DTDs or entities.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from xml.parsers import expat

from snhc.content.diagnostics import Diagnostic
from snhc.content.errors import ParseError
from snhc.content.vrml import fields as F
from snhc.content.vrml.entities import EntityGuard
from snhc.content.vrml.nodes import x3d_specs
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

_IGNORED_ATTRS = {"class", "id", "style", "containerField", "DEF", "USE"}
# Elements that are statements, not nodes: each has a _start_<tag> and maybe an _end_<tag>.
_STATEMENTS = {"Scene", "field", "fieldValue", "ProtoDeclare", "ProtoInterface", "ProtoBody",
               "ExternProtoDeclare", "ProtoInstance", "IS", "connect", "ROUTE"}
_IGNORED_ELEMENTS = {"component", "unit", "IMPORT", "EXPORT", "X3D", "head", "meta"}


@dataclass
class _Frame:
    """One open element: what it is and what it collects."""

    tag: str
    loc: Loc
    node: Node | None = None
    spec: NodeSpec | None = None
    container: str | None = None
    decl: FieldDecl | None = None  # <field>/<fieldValue>: the field being given nodes
    proto: ProtoDef | None = None  # ProtoDeclare / ExternProtoDeclare / ProtoInstance
    nodes: list[Node] = field(default_factory=list)  # Scene, ProtoBody, fieldValue children
    text: list[str] = field(default_factory=list)  # a Script's character data (its code)
    skip: bool = False  # inside a USE element or an ignored element
    opened: bool = False  # the node is open in the current scope until the element ends

    # The handler that made a frame set what its end handler reads: these say so to the types.
    def the_node(self) -> Node:
        assert self.node is not None
        return self.node

    def the_decl(self) -> FieldDecl:
        assert self.decl is not None
        return self.decl

    def the_proto(self) -> ProtoDef:
        assert self.proto is not None
        return self.proto


class X3DReader:
    def __init__(self, text: str, filename: str, resolver, budget: Budget,
                 diagnostics: list[Diagnostic], max_depth: int,
                 max_bytes: int | None = None) -> None:
        self.text = text
        self.max_bytes = max_bytes  # the limit on the text after entity expansion
        self.filename = filename
        self.resolver = resolver
        self.budget = budget
        self.diagnostics = diagnostics
        self.max_depth = max_depth
        self.specs = x3d_specs()
        self.stack: list[_Frame] = []
        self.scopes = [Scope()]
        self.roots: list[Node] = []
        self.meta: dict[str, str] = {}
        self.seen_x3d = False

    def parse(self) -> Scene:
        p = expat.ParserCreate()
        p.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
        p.StartElementHandler = self._start
        p.EndElementHandler = self._end
        p.CharacterDataHandler = self._chars
        if self.max_bytes is not None:  # refused before expat expands anything
            guard = EntityGuard(self.text, self.max_bytes, self._loc, lambda: p.CurrentByteIndex)
            p.EntityDeclHandler = guard.declare
            p.EndDoctypeDeclHandler = guard.check
        self.p = p
        try:
            p.Parse(self.text, True)
        except expat.ExpatError as exc:
            raise ParseError(f"XML error: {expat.ErrorString(exc.code)}", self.filename,
                             exc.lineno, exc.offset + 1) from None
        if not self.seen_x3d:
            raise ParseError("not an X3D file: no <X3D> root element", self.filename, 1, 1)
        top = self.scopes[0]
        return Scene(self.roots, top.protos, top.routes, self.diagnostics, self.filename,
                     top.defs, self.meta)

    # -- helpers -----------------------------------------------------------------------

    def _loc(self) -> Loc:
        return (self.filename, self.p.CurrentLineNumber, self.p.CurrentColumnNumber + 1)

    def _warn(self, loc: Loc, message: str, code: str) -> None:
        self.diagnostics.append(Diagnostic(code, message, *loc))

    def _error(self, loc: Loc, message: str) -> ParseError:
        return ParseError(message, loc[0], loc[1], loc[2])

    def _value(self, text: str, ftype: str, loc: Loc, what: str) -> object:
        if ftype in F.NODE_TYPES:
            raise self._error(loc, f"{what}: a node field cannot be given as an attribute")
        try:
            return F.parse_text(text, ftype, self.filename,
                                lambda m, _p: self._warn(loc, m, "vrml/field-values"))
        except ParseError as exc:
            raise self._error(loc, f"{what}: {exc.message}") from None

    def _in_proto_body(self) -> bool:
        return len(self.scopes) > 1

    # -- element handlers --------------------------------------------------------------

    def _start(self, tag: str, attrs: dict[str, str]) -> None:
        loc = self._loc()
        parent = self.stack[-1] if self.stack else None
        if len(self.stack) > self.max_depth:
            raise self._error(loc, f"elements nested deeper than {self.max_depth} (max_depth)")
        if parent is None and tag != "X3D":
            raise self._error(loc, f"not an X3D file: the root element is <{tag}>, not <X3D>")
        if parent is not None and parent.skip:
            self.stack.append(_Frame(tag, loc, skip=True))
            return
        handler = getattr(self, "_start_" + tag) if tag in _STATEMENTS else None
        if tag == "X3D":
            self.seen_x3d = True
        if handler is not None:
            frame = handler(tag, attrs, loc, parent)
        elif tag in _IGNORED_ELEMENTS:
            frame = _Frame(tag, loc, skip=tag not in ("X3D", "head"))
            if tag == "meta" and "name" in attrs:
                old = self.meta.get(attrs["name"])
                self.meta[attrs["name"]] = attrs.get("content", "") if old is None \
                    else old + "\n" + attrs.get("content", "")
        else:
            frame = self._start_node(tag, attrs, loc)
        self.stack.append(frame)

    def _end(self, tag: str) -> None:
        frame = self.stack.pop()
        if frame.opened:
            self.scopes[-1].close()
        if frame.skip and frame.node is None:
            return
        handler = getattr(self, "_end_" + tag, None) if tag in _STATEMENTS else None
        if handler is not None:
            handler(frame)
        elif frame.node is not None:
            node = frame.node
            source = "".join(frame.text).strip()
            url = node.fields.get("url")
            if source and isinstance(url, list):  # a Script's code (CDATA), kept in url as
                url.append("ecmascript:" + source)  # VRML97 keeps it
            if node.type == "Inline" and not frame.skip and not self._in_proto_body() \
                    and self.resolver is not None and isinstance(url, list):
                node.body = self.resolver.inline([str(u) for u in url], frame.loc)
            self._attach(node, frame.container, frame.loc)

    def _chars(self, data: str) -> None:
        frame = self.stack[-1] if self.stack else None
        if frame is not None and frame.node is not None and frame.node.type == "Script" \
                and not frame.skip:
            frame.text.append(data)

    # -- nodes -------------------------------------------------------------------------

    def _start_node(self, tag: str, attrs: dict[str, str], loc: Loc) -> _Frame:
        use = attrs.get("USE")
        if use is not None:
            node = self.scopes[-1].defs.get(use)
            if node is None:
                self._warn(loc, f"USE of undefined name {use!r} (ignored)", "vrml/undefined-use")
                return _Frame(tag, loc, skip=True)
            if self.scopes[-1].encloses(node):
                raise self._error(loc, f"USE {use} inside the {node.type} it names (DEF at "
                                       f"line {node.loc[1]}): a cycle")
            spec = self.specs.get(node.type)
            container = attrs.get("containerField") or (spec.container if spec else "children")
            return _Frame(tag, loc, node=node, container=container, skip=True)
        self.budget.spend(loc)
        spec = self.specs.get(tag)
        if spec is None:
            self._warn(loc, f"unknown node type {tag!r}: attributes kept as strings",
                       "vrml/unknown-node")
            spec = NodeSpec(tag, {}, {})
        elif tag == "Script":
            spec = NodeSpec(tag, dict(spec.fields), dict(spec.events), spec.container)
        node = Node(tag, spec.make_fields(), attrs.get("DEF"), loc)
        self._set_attrs(node, spec, attrs, loc, known=tag in self.specs)
        if node.def_name:
            self.scopes[-1].defs[node.def_name] = node
        self.scopes[-1].open(node)
        container = attrs.get("containerField") or spec.container
        return _Frame(tag, loc, node=node, spec=spec, container=container, opened=True)

    def _set_attrs(self, node: Node, spec: NodeSpec, attrs: dict[str, str], loc: Loc,
                   known: bool) -> None:
        for name, text in attrs.items():
            if name in _IGNORED_ATTRS or name.startswith("xmlns"):
                continue
            decl = spec.lookup(name)
            if decl is None or decl.kind not in ("field", "exposedField"):
                if known:
                    self._warn(loc, f"unknown field {name!r} in {node.type} (ignored)",
                               "vrml/unknown-field")
                else:
                    node.fields[name] = text
                continue
            node.fields[name] = self._value(text, decl.type, loc, f"{node.type}.{name}")

    def _attach(self, node: Node, container: str | None, loc: Loc) -> None:
        """Put a finished node where its parent element collects it."""
        parent = self.stack[-1] if self.stack else None
        if parent is None or parent.tag == "X3D":
            raise self._error(loc, f"node {node.type} outside <Scene>")
        if parent.tag in ("Scene", "ProtoBody"):
            parent.nodes.append(node)
            return
        if parent.tag in ("field", "fieldValue"):
            if parent.decl is None or parent.decl.type not in F.NODE_TYPES:
                self._warn(loc, f"node {node.type} inside a <{parent.tag}> that is not a node "
                                f"field (ignored)", "x3d/misplaced")
            else:
                parent.nodes.append(node)
            return
        if parent.node is None or parent.skip:
            self._warn(loc, f"node {node.type} inside <{parent.tag}> (ignored)", "x3d/misplaced")
            return
        container = container or "children"
        target = parent.node
        decl = parent.spec.lookup(container) if parent.spec else None
        if decl is None and parent.spec is not None and parent.spec.fields:
            self._warn(loc, f"{target.type} has no field {container!r} for {node.type} "
                            f"(kept there anyway)", "x3d/container")
        if decl is not None and decl.type == "SFNode":
            if target.fields.get(container) is not None:
                self._warn(loc, f"{target.type}.{container} given twice: the last one kept",
                           "x3d/container")
            target.fields[container] = node
            return
        value = target.fields.get(container)
        if not isinstance(value, list):
            value = target.fields[container] = []
        value.append(node)

    # -- Script and PROTO interface fields ---------------------------------------------

    def _field_decl(self, attrs: dict[str, str], loc: Loc) -> FieldDecl:
        name, ftype = attrs.get("name"), attrs.get("type")
        kind = ACCESS_KINDS.get(attrs.get("accessType", "initializeOnly"))
        if not name or ftype not in F.FIELD_TYPES or kind is None:
            raise self._error(loc, "<field> needs a name, a known type and accessType")
        value = F.default_value(ftype)
        if "value" in attrs and kind in ("field", "exposedField"):
            value = self._value(attrs["value"], ftype, loc, f"field {name}")
        return FieldDecl(kind, ftype, name, value)

    def _start_field(self, tag, attrs, loc, parent) -> _Frame:
        decl = self._field_decl(attrs, loc)
        return _Frame(tag, loc, decl=decl)

    def _end_field(self, frame: _Frame) -> None:
        decl = frame.the_decl()
        if decl.type == "MFNode":
            decl = decl._replace(default=list(frame.nodes))
        elif decl.type == "SFNode" and frame.nodes:
            decl = decl._replace(default=frame.nodes[-1])
        parent = self.stack[-1] if self.stack else None
        if parent is None:
            return
        if parent.proto is not None and parent.tag in ("ProtoInterface", "ExternProtoDeclare"):
            target = parent.proto.spec
        elif parent.node is not None and parent.node.type == "Script" and not parent.skip \
                and parent.spec is not None:
            target = parent.spec
            if decl.kind in ("field", "exposedField"):
                parent.node.fields[decl.name] = decl.default
        else:
            self._warn(frame.loc, f"<field> inside <{parent.tag}> (ignored)", "x3d/misplaced")
            return
        (target.fields if decl.kind in ("field", "exposedField") else target.events)[
            decl.name] = decl

    # -- PROTO declarations and instances ----------------------------------------------

    def _start_ProtoDeclare(self, tag, attrs, loc, parent) -> _Frame:
        name = attrs.get("name")
        if not name:
            raise self._error(loc, "<ProtoDeclare> needs a name")
        proto = ProtoDef(name, NodeSpec(name, {}, {}), None, loc)
        return _Frame(tag, loc, proto=proto)

    def _end_ProtoDeclare(self, frame: _Frame) -> None:
        proto = frame.the_proto()
        if proto.body is None:
            self._warn(frame.loc, f"ProtoDeclare {proto.name} has no ProtoBody",
                       "vrml/empty-proto")
            proto.body = []
        self.scopes[-1].protos[proto.name] = proto

    def _start_ProtoInterface(self, tag, attrs, loc, parent) -> _Frame:
        if parent is None or parent.tag != "ProtoDeclare":
            raise self._error(loc, "<ProtoInterface> outside <ProtoDeclare>")
        return _Frame(tag, loc, proto=parent.proto)

    def _end_ProtoInterface(self, frame: _Frame) -> None:
        pass

    def _start_ProtoBody(self, tag, attrs, loc, parent) -> _Frame:
        if parent is None or parent.tag != "ProtoDeclare":
            raise self._error(loc, "<ProtoBody> outside <ProtoDeclare>")
        self.scopes.append(Scope(proto=parent.proto))
        return _Frame(tag, loc, proto=parent.proto)

    def _end_ProtoBody(self, frame: _Frame) -> None:
        scope = self.scopes.pop()
        proto = frame.the_proto()
        proto.body = frame.nodes
        proto.routes = scope.routes

    def _start_ExternProtoDeclare(self, tag, attrs, loc, parent) -> _Frame:
        name = attrs.get("name")
        if not name:
            raise self._error(loc, "<ExternProtoDeclare> needs a name")
        value = self._value(attrs.get("url", ""), "MFString", loc, "ExternProtoDeclare.url")
        urls = [str(u) for u in value] if isinstance(value, list) else []
        return _Frame(tag, loc, proto=ProtoDef(name, NodeSpec(name, {}, {}), None, loc,
                                               url=urls))

    def _end_ExternProtoDeclare(self, frame: _Frame) -> None:
        proto = frame.the_proto()
        urls = proto.url or []
        found = None
        for url in urls:
            if url.startswith("#"):
                found = found or find_proto(self.scopes, url[1:])
        if found is None and self.resolver is not None:
            found = self.resolver.extern_proto([u for u in urls if not u.startswith("#")],
                                               frame.loc)
        elif found is None:
            self._warn(frame.loc, f"ExternProtoDeclare {proto.name}: no folder to look in",
                       "vrml/externproto")
        if found is not None:
            for problem in adopt(proto, found):
                self._warn(frame.loc, problem, "vrml/externproto")
        self.scopes[-1].protos[proto.name] = proto

    def _start_ProtoInstance(self, tag, attrs, loc, parent) -> _Frame:
        if "USE" in attrs:
            return self._start_node(tag, attrs, loc)
        name = attrs.get("name", "")
        proto = find_proto(self.scopes, name)
        if proto is None:
            self._warn(loc, f"ProtoInstance of undeclared PROTO {name!r} (ignored)",
                       "vrml/undeclared-proto")
            return _Frame(tag, loc, skip=True)
        self.budget.spend(loc)
        node = Node(name, proto.spec.make_fields(), attrs.get("DEF"), loc, None, proto)
        if node.def_name:
            self.scopes[-1].defs[node.def_name] = node
        self.scopes[-1].open(node)
        return _Frame(tag, loc, node=node, spec=proto.spec, proto=proto,
                      container=attrs.get("containerField") or "children", opened=True)

    def _end_ProtoInstance(self, frame: _Frame) -> None:
        node = frame.the_node()
        if frame.skip:  # a USE
            self._attach(node, frame.container, frame.loc)
            return
        if not self._in_proto_body():
            proto = frame.the_proto()
            fresh_defaults(proto, node.fields, self.budget)
            node.body = instantiate(proto, node.fields, self.budget, frame.loc)
        self._attach(node, frame.container, frame.loc)

    def _start_fieldValue(self, tag, attrs, loc, parent) -> _Frame:
        if parent is None or parent.tag != "ProtoInstance" or parent.node is None \
                or parent.spec is None:
            raise self._error(loc, "<fieldValue> outside <ProtoInstance>")
        name = attrs.get("name", "")
        decl = parent.spec.lookup(name)
        if decl is None or decl.kind not in ("field", "exposedField"):
            self._warn(loc, f"PROTO {parent.node.type} has no field {name!r} (ignored)",
                       "vrml/unknown-field")
            return _Frame(tag, loc, skip=True)
        if "value" in attrs:
            parent.node.fields[name] = self._value(attrs["value"], decl.type, loc,
                                                   f"fieldValue {name}")
        return _Frame(tag, loc, decl=decl)

    def _end_fieldValue(self, frame: _Frame) -> None:
        fields = self.stack[-1].the_node().fields
        decl = frame.the_decl()
        if decl.type == "MFNode":
            fields[decl.name] = list(frame.nodes)
        elif decl.type == "SFNode" and frame.nodes:
            fields[decl.name] = frame.nodes[-1]

    def _start_IS(self, tag, attrs, loc, parent) -> _Frame:
        if not self._in_proto_body() or parent is None or parent.node is None:
            raise self._error(loc, "<IS> outside a node in a <ProtoBody>")
        return _Frame(tag, loc, node=None, spec=parent.spec, proto=self.scopes[-1].proto)

    def _end_IS(self, frame: _Frame) -> None:
        pass

    def _start_connect(self, tag, attrs, loc, parent) -> _Frame:
        if parent is None or parent.tag != "IS":
            raise self._error(loc, "<connect> outside <IS>")
        owner = self.stack[-2]
        node_field, proto_field = attrs.get("nodeField", ""), attrs.get("protoField", "")
        decl = owner.spec.lookup(node_field) if owner.spec else None
        proto = parent.the_proto()
        iface = proto.spec.lookup(proto_field)
        if iface is None:
            self._warn(loc, f"IS {proto_field!r}: no such field in PROTO {proto.name}", "vrml/is")
        elif decl is not None and decl.type != iface.type:
            self._warn(loc, f"IS {proto_field!r}: {iface.type} mapped to {decl.type}", "vrml/is")
        elif iface.kind in ("field", "exposedField") and is_field_target(decl, node_field):
            owner.the_node().fields[node_field] = IsRef(proto_field)
        return _Frame(tag, loc, skip=True)

    # -- Scene, ROUTE ------------------------------------------------------------------

    def _start_Scene(self, tag, attrs, loc, parent) -> _Frame:
        if parent is None or parent.tag != "X3D":
            raise self._error(loc, "<Scene> outside <X3D>")
        return _Frame(tag, loc)

    def _end_Scene(self, frame: _Frame) -> None:
        self.roots.extend(frame.nodes)

    def _start_ROUTE(self, tag, attrs, loc, parent) -> _Frame:
        parts = [attrs.get(k, "") for k in ("fromNode", "fromField", "toNode", "toField")]
        if not all(parts):
            raise self._error(loc, "<ROUTE> needs fromNode, fromField, toNode and toField")
        for name in (parts[0], parts[2]):
            if name not in self.scopes[-1].defs:
                self._warn(loc, f"ROUTE names {name!r}, which is not DEFined", "vrml/route")
        self.scopes[-1].routes.append(Route(parts[0], parts[1], parts[2], parts[3], loc))
        return _Frame(tag, loc, skip=True)
