"""Reading H-Anim and scene nodes: node kinds, field values with their defaults, transforms."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from snhc.content.errors import ParseError
from snhc.content.vrml.scene import Node

HUMANOID = {"Humanoid", "HAnimHumanoid"}
JOINT = {"Joint", "HAnimJoint"}
SEGMENT = {"Segment", "HAnimSegment"}
SITE = {"Site", "HAnimSite"}
GROUPS = {"Group", "Collision", "Anchor", "Billboard", "StaticGroup", "CADPart", "CADAssembly"}
PRIMITIVES = {"Box", "Sphere", "Cylinder", "Cone"}

_LARGEST = float(np.finfo(np.float32).max)  # a Body holds float32 positions


def get(node: Node, name: str, default: Any) -> Any:
    """A field value; EXTERNPROTO interfaces carry no defaults, so None means the default.
    Any: a field's Python type follows its VRML type (SFNode a Node, MFFloat a list, ...)."""
    value = node.fields.get(name)
    return default if value is None else value


def label(node: Node) -> str:
    """How a report names a node: its DEF name, else its name field, else its type."""
    return node.def_name or str(get(node, "name", "")) or node.type


def rotation_matrix(rotation) -> np.ndarray:
    """3x3 matrix of a VRML SFRotation (axis x y z, angle in radians)."""
    x, y, z, angle = (float(v) for v in rotation)
    norm = math.sqrt(x * x + y * y + z * z)
    if norm < 1e-12 or angle == 0.0:
        return np.eye(3)
    x, y, z = x / norm, y / norm, z / norm
    c, s, t = math.cos(angle), math.sin(angle), 1 - math.cos(angle)
    return np.array(
        [
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
        ]
    )


def _affine(lin: np.ndarray | None = None, shift=None) -> np.ndarray:
    m = np.eye(4)
    if lin is not None:
        m[:3, :3] = lin
    if shift is not None:
        m[:3, 3] = shift
    return m


def transform_matrix(node: Node) -> np.ndarray:
    """T · C · R · SR · S · SR⁻¹ · C⁻¹, the VRML Transform order (ISO/IEC 14772-1 6.52)."""
    t = np.asarray(get(node, "translation", (0, 0, 0)), float)
    c = np.asarray(get(node, "center", (0, 0, 0)), float)
    r = rotation_matrix(get(node, "rotation", (0, 0, 1, 0)))
    sr = rotation_matrix(get(node, "scaleOrientation", (0, 0, 1, 0)))
    scale = np.asarray(get(node, "scale", (1, 1, 1)), float)
    # VRML requires scale > 0; a zero is an unset EXTERNPROTO field (its type default).
    s = np.diag(np.where(scale == 0, 1.0, scale))
    lin = r @ sr @ s @ sr.T
    return _affine(lin, t + c - lin @ c)


def finite(values: np.ndarray, node: Node) -> np.ndarray:
    """`values`, if every number fits a float32: huge scales and translations overflow."""
    if not (np.abs(values) <= _LARGEST).all():  # also false for nan
        raise ParseError(f"{node.type}: coordinates overflow here (scale or translation too "
                         "large)", *node.loc)
    return values
