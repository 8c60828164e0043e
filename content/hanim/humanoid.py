"""Finding the humanoid in a scene: its node, its skeleton roots, its name, and every Joint
and Segment node the file declares (to report those outside the skeleton)."""

from __future__ import annotations

import re

from snhc.content.hanim.nodes import HUMANOID, JOINT, SEGMENT, get
from snhc.content.vrml.scene import Node, Scene


def find_humanoids(scene: Scene) -> list[Node]:
    """Every Humanoid / HAnimHumanoid node in the scene, in file order."""
    return [n for n in scene.walk() if n.type in HUMANOID]


def top_joints(scene: Scene) -> list[Node]:
    """Joints not inside another joint (for a file without a Humanoid node)."""
    inner: set[int] = set()
    joints = [n for n in scene.walk() if n.type in JOINT]
    for j in joints:
        stack = list(get(j, "children", []))
        while stack:
            n = stack.pop()
            if n is None or id(n) in inner:
                continue
            inner.add(id(n))
            stack.extend(n.children_nodes())
    return [j for j in joints if id(j) not in inner]


def humanoid_body(humanoid: Node) -> list[Node]:
    """The skeleton: `humanoidBody` (H-Anim 1.x) and/or `skeleton` (HAnim 2001, X3D)."""
    out, seen = [], set()
    for name in ("humanoidBody", "skeleton"):
        for node in get(humanoid, name, []) or []:
            if node is not None and id(node) not in seen:
                seen.add(id(node))
                out.append(node)
    return out


def declared(scene: Scene) -> dict[str, list[Node]]:
    """Every distinct Joint and Segment node in the file, inside the humanoid or not."""
    out: dict[str, list[Node]] = {"Joint": [], "Segment": []}
    for node in scene.walk():
        if node.type in JOINT:
            out["Joint"].append(node)
        elif node.type in SEGMENT:
            out["Segment"].append(node)
    return out


def humanoid_name(humanoid: Node | None, scene: Scene) -> str:
    """The body's name: the Humanoid's `humanoidVersion` info when it names one, else the
    file's stem."""
    if humanoid is not None:
        for info in get(humanoid, "info", []) or []:
            key, _, value = str(info).partition("=")
            # "Nancy V1.2b" names a body; a bare "2.0" (BoxMan) is only a spec version
            if key.strip() == "humanoidVersion" and re.search(r"[A-Za-z]", value):
                return value.strip()
    stem = scene.file.replace("\\", "/").rsplit("/", 1)[-1]
    return stem.split(".")[0] or "humanoid"
