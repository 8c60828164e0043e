"""VRML97 (ISO/IEC 14772-1) and X3D XML parser: model files → a `Scene` of `Node`s.

See docs/vrml-parser.md for what is supported, the value types and the limits.
"""

from snhc.content.vrml.fields import Image
from snhc.content.vrml.loader import MAX_BYTES, MAX_DEPTH, MAX_NODES, parse_file, parse_string
from snhc.content.vrml.protos import ProtoDef
from snhc.content.vrml.scene import FieldDecl, Node, Route, Scene

__all__ = [
    "MAX_BYTES", "MAX_DEPTH", "MAX_NODES", "FieldDecl", "Image", "Node", "ProtoDef", "Route",
    "Scene", "parse_file", "parse_string",
]
