"""Checks a converted body passes before it goes into a pack, each found problem a warning.

- Coordinates beyond the float32 range a Body holds (`point [ 1e300 0 0 ]`): the faces using
  them are dropped by the triangulation; here they are counted and named.
- Material values outside VRML's ranges (colours and intensities in [0, 1]): clamped.
- Names and rights text holding non-printable characters (terminal escapes): escaped, so
  the pack never stores them raw (`snhc.content.printable`).
"""

from __future__ import annotations

import numpy as np

from snhc.content.diagnostics import Diagnostic
from snhc.content.model import Body, Material
from snhc.content.printable import printable
from snhc.content.vrml.scene import Scene

_LARGEST = float(np.finfo(np.float32).max)
_COLOURS = ("diffuse", "specular", "emissive")
_SCALARS = ("ambient_intensity", "shininess", "transparency")


def far_points(scene: Scene) -> list[Diagnostic]:
    """One warning per Coordinate node holding points no float32 can hold."""
    out = []
    for node in scene.walk():
        points = node.fields.get("point") if node.type == "Coordinate" else None
        if not isinstance(points, np.ndarray) or not points.size:
            continue
        with np.errstate(invalid="ignore"):
            bad = int((~(np.abs(points) <= _LARGEST)).any(axis=-1).sum())
        if bad:
            out.append(Diagnostic("content/far-points", f"Coordinate: {bad} point(s) beyond the "
                                  "float32 range (e.g. 1e300): dropped with the faces that use "
                                  "them", *node.loc))
    return out


def clamp_materials(materials: list[Material]) -> list[Diagnostic]:
    """Clamp every material value into [0, 1] (in place); one warning per material changed."""
    out = []
    for m in materials:
        changed = []
        for name in _COLOURS:
            value = getattr(m, name)
            fixed = tuple(float(np.clip(v, 0.0, 1.0)) for v in value)
            if fixed != tuple(value):
                setattr(m, name, fixed)
                changed.append(f"{name} {_show(value)}")
        for name in _SCALARS:
            scalar = getattr(m, name)
            clamped = float(np.clip(scalar, 0.0, 1.0))
            if clamped != scalar:
                setattr(m, name, clamped)
                changed.append(f"{name} {scalar:g}")
        if changed:
            out.append(Diagnostic("content/material-range", f"material {printable(m.name)!r}: "
                                  + ", ".join(changed) + " outside [0, 1]: clamped"))
    return out


def _show(values: tuple[float, ...]) -> str:
    return " ".join(f"{v:g}" for v in values)


def escape_text(body: Body) -> list[Diagnostic]:
    """Escape non-printable characters in every name and provenance text (in place)."""
    texts = [body.name, *body.provenance.values(), *body.provenance.keys()]
    texts += [j.name for j in body.joints] + [j.source_name for j in body.joints]
    texts += [s.name for s in body.segments] + [m.name for m in body.materials]
    if all(t.isprintable() for t in texts):
        return []
    body.name = printable(body.name)
    body.provenance = {printable(k): printable(v) for k, v in body.provenance.items()}
    for j in body.joints:
        j.name, j.source_name = printable(j.name), printable(j.source_name)
    for s in body.segments:
        s.name = printable(s.name)
    for m in body.materials:
        m.name = printable(m.name)
    return [Diagnostic("content/escaped-text", "non-printable characters (such as terminal "
                       "escapes) in names or rights text: escaped")]
