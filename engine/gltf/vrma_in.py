"""VRM Animation in: a `.vrma` file (VRMC_vrm_animation) as a motion, retargeted onto a body
as BAPs by the same solver as BVH mocap (engine/bvh/retarget.py).

    clip = import_vrma("idle_loop.vrma", body)           # a BapClip, like import_bvh

The file's humanoid bones (its `humanBones` map) are the motion's joints, named by their VRM
bone names (the "VRM 1.0" family of content.rigs). Their animation is sampled at uniform
times (the keys' own rate when they are 20 per second or more, else 30 fps; LINEAR is slerp,
STEP holds, CUBICSPLINE takes its values without the tangents) and turned into rotations
relative to the file's rest pose, which may have any rest rotations (test.vrma has them):
R_rel = R_world(t) * R_world(rest)^T. The solver then takes the rest poses into account (a
VRM rest pose is a T-pose) as it does for BVH; the hips' vertical place is measured from VRM's
floor, y = 0.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from snhc.content.bap import BapClip
from snhc.content.diagnostics import Diagnostic
from snhc.content.gltf import Document
from snhc.content.gltf.rig import Nodes, ancestors
from snhc.content.load import LoadedBody, load_body
from snhc.content.model import Body
from snhc.content.rigs import FAMILIES
from snhc.engine.bvh.reader import Bvh, BvhJoint
from snhc.engine.bvh.retarget import Retargeted, retarget
from snhc.engine.pose import quat

EXTENSION = "VRMC_vrm_animation"
DEFAULT_FPS = 30.0
MAX_FRAMES = 1 << 20


@dataclass
class VrmaMotion(Bvh):
    """A VRM Animation as the retargeting solver reads a BVH: its humanoid bones as joints,
    their rotations relative to the rest pose, the hips' path."""

    rotations: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 3, 3)))
    translations: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 3)))

    def local_rotations(self, frames: np.ndarray | None = None) -> np.ndarray:
        return self.rotations if frames is None else self.rotations[frames]

    def local_translations(self, frames: np.ndarray | None = None) -> np.ndarray:
        return self.translations if frames is None else self.translations[frames]

    def turning(self) -> np.ndarray:
        return np.ones(len(self.joints), dtype=bool)  # every bone has its rotation track


def read_vrma(path: str | Path, fps: float | None = None) -> VrmaMotion:
    """The humanoid motion of a .vrma file, sampled at `fps` (default: module docstring)."""
    doc = Document(path)
    doc.check_extensions()
    ext = doc.extensions.get(EXTENSION)
    bones = ext.get("humanoid", {}).get("humanBones") if isinstance(ext, dict) else None
    if not isinstance(bones, dict) or not bones:
        raise doc.error(f"not a VRM Animation: no {EXTENSION} humanoid bones")
    nodes = Nodes.read(doc)
    joints = {str(b): v["node"] for b, v in bones.items()
              if isinstance(v, dict) and isinstance(v.get("node"), int)}
    for bone, node in joints.items():
        doc.item("nodes", node, f"the {bone} bone")
    animations = doc.list("animations")
    if not animations:
        raise doc.error("a VRM Animation without an animation")
    tracks, end = _tracks(doc, animations[0])
    rate = fps or _rate(tracks)
    if not (np.isfinite(rate) and 0 < rate <= 1000):
        raise doc.error(f"frame rate {rate} is not in 0..1000")
    count = int(np.floor(end * rate + 1e-3)) + 1  # key times are float32: a last key at
    # 58/30 s reads as 57.99999 frames
    if count > MAX_FRAMES:
        raise doc.error(f"{end:g} s at {rate:g} fps is over {MAX_FRAMES} frames")
    times = np.arange(count) / rate
    world = _world(nodes, tracks, times)  # (F, N, 4, 4)
    return _motion(doc, nodes, joints, world, rate)


def import_vrma(path: str | Path, body: Body | str | Path | None = None,
                fps: float | None = None,
                progress: Callable[[int], None] | None = None) -> BapClip:
    """A .vrma retargeted onto `body` (default: the built-in avatar; a spec is loaded with
    `load_body`) as a BapClip, like `import_bvh`: clip.diagnostics ends with the
    "vrma/mapping" note (what was mapped, what left out)."""
    loaded = body if isinstance(body, Body) else load_body(body)
    result = retarget_vrma(read_vrma(path, fps), loaded, progress)
    if isinstance(loaded, LoadedBody) and loaded is not body:  # loaded here: say what it said
        result.clip.diagnostics[:0] = loaded.diagnostics
    result.clip.diagnostics.append(Diagnostic("vrma/mapping", result.report(),
                                              result.clip.source, severity="note"))
    return result.clip


def retarget_vrma(motion: VrmaMotion, body: Body,
                  progress: Callable[[int], None] | None = None) -> Retargeted:
    return retarget(motion, body, None, progress, families={"VRM 1.0": FAMILIES["VRM 1.0"]},
                    floor=0.0)


# -- the animation's samplers ---------------------------------------------------------------------
@dataclass
class _Track:
    node: int
    path: str  # "rotation" or "translation"
    times: np.ndarray  # (K,)
    values: np.ndarray  # (K, 4) xyzw or (K, 3)
    step: bool


def _tracks(doc: Document, animation: dict[str, Any]) -> tuple[list[_Track], float]:
    samplers = animation.get("samplers", [])
    out, end = [], 0.0
    for c, channel in enumerate(animation.get("channels", [])):
        target = channel.get("target", {})
        path = target.get("path")
        if path not in ("rotation", "translation") or not isinstance(target.get("node"), int):
            continue  # scale, weights (expressions) and pointer targets are not a body's
        if not isinstance(channel.get("sampler"), int) or not 0 <= channel["sampler"] < len(
                samplers):
            raise doc.error(f"animations[0].channels[{c}] names no sampler")
        sampler = samplers[channel["sampler"]]
        times = doc.accessor(sampler.get("input"), "an animation input").astype(np.float64)
        values = doc.accessor(sampler.get("output"), "an animation output").astype(np.float64)
        mode = sampler.get("interpolation", "LINEAR")
        if mode == "CUBICSPLINE":
            values = values[1::3]  # (in-tangent, value, out-tangent) per key: the values
        width = 4 if path == "rotation" else 3
        if values.shape != (len(times), width) or len(times) == 0:
            raise doc.error(f"animations[0].channels[{c}]: {len(times)} key times and "
                            f"{len(values)} {path} values")
        if np.any(np.diff(times) < 0) or not np.isfinite(times).all():
            raise doc.error(f"animations[0].channels[{c}]: key times are not increasing")
        out.append(_Track(target["node"], path, times, values, mode == "STEP"))
        end = max(end, float(times[-1]))
    return out, end


def _rate(tracks: list[_Track]) -> float:
    """The keys' own rate where they are dense (20 a second or more), else DEFAULT_FPS."""
    steps = np.concatenate([np.diff(t.times) for t in tracks]) if tracks else np.zeros(0)
    steps = steps[steps > 1e-6]
    if not len(steps):
        return DEFAULT_FPS
    rate = 1.0 / float(np.median(steps))
    rate = float(round(rate)) if abs(rate - round(rate)) < 1e-3 * rate else rate
    return rate if rate >= 20.0 else DEFAULT_FPS


def _sample(track: _Track, times: np.ndarray) -> np.ndarray:
    k = np.clip(np.searchsorted(track.times, times, side="right") - 1, 0, len(track.times) - 1)
    k1 = np.minimum(k + 1, len(track.times) - 1)
    span = track.times[k1] - track.times[k]
    alpha = np.where(span > 0, (times - track.times[k]) / np.where(span > 0, span, 1), 0.0)
    alpha = np.clip(alpha, 0.0, 1.0) * (not track.step)
    if track.path == "translation":
        return (1 - alpha[:, None]) * track.values[k] + alpha[:, None] * track.values[k1]
    wxyz = track.values[:, [3, 0, 1, 2]]
    wxyz = wxyz / np.linalg.norm(wxyz, axis=1, keepdims=True)
    return quat.slerp(wxyz[k], wxyz[k1], alpha)


def _world(nodes: Nodes, tracks: list[_Track], times: np.ndarray) -> np.ndarray:
    """(F, N, 4, 4) every node's world matrix at each time (untracked parts at rest)."""
    count = len(nodes.names)
    local = np.broadcast_to(nodes.local, (len(times), count, 4, 4)).copy()
    scale = np.linalg.norm(nodes.local[:, :3, :3], axis=1)  # (N, 3) column norms: the scale
    for track in tracks:
        if not 0 <= track.node < count:
            continue
        value = _sample(track, times)
        if track.path == "translation":
            local[:, track.node, :3, 3] = value
        else:
            local[:, track.node, :3, :3] = quat.to_matrix(value) * scale[track.node]
    world = np.empty_like(local)
    for n in _order(nodes.parents):
        p = int(nodes.parents[n])
        world[:, n] = local[:, n] if p < 0 else world[:, p] @ local[:, n]
    return world


def _order(parents: np.ndarray) -> list[int]:
    depth = [len(ancestors(parents, n)) for n in range(len(parents))]
    return sorted(range(len(parents)), key=lambda n: depth[n])


def _rotation(m: np.ndarray) -> np.ndarray:
    """The rotation of (..., 3, 3) matrices with a uniform scale."""
    return m / np.cbrt(np.linalg.det(m))[..., None, None]


def _motion(doc: Document, nodes: Nodes, joints: dict[str, int], world: np.ndarray,
            rate: float) -> VrmaMotion:
    """The humanoid bones as a BVH-like skeleton (parents first) with relative rotations."""
    members = set(joints.values())
    order = sorted(joints, key=lambda b: len(ancestors(nodes.parents, joints[b])))
    index = {joints[b]: i for i, b in enumerate(order)}
    parent = [next((index[a] for a in ancestors(nodes.parents, joints[b]) if a in members), -1)
              for b in order]
    if parent.count(-1) != 1:
        raise doc.error("the humanoid bones do not form one tree under the hips")
    picked = np.array([joints[b] for b in order])
    rest = nodes.world[picked]
    rest_rot = _rotation(rest[:, :3, :3])
    rel = _rotation(world[:, picked, :3, :3]) @ rest_rot.transpose(0, 2, 1)  # (F, B, 3, 3)
    local = rel.copy()
    for b, p in enumerate(parent):
        if p >= 0:
            local[:, b] = rel[:, p].transpose(0, 2, 1) @ rel[:, b]
    offsets = np.array([rest[b, :3, 3] - (rest[p, :3, 3] if p >= 0 else 0.0)
                        for b, p in enumerate(parent)])
    trans = np.broadcast_to(offsets, (len(world), len(order), 3)).copy()
    root = parent.index(-1)
    trans[:, root] = world[:, picked[root], :3, 3]
    bvh_joints = [BvhJoint(b, parent[i], offsets[i], (), 0) for i, b in enumerate(order)]
    return VrmaMotion(bvh_joints, 1.0 / rate, np.zeros((len(world), 0)), source=doc.source,
                      rotations=local, translations=trans)
