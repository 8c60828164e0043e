"""The body model: what a content pack holds and what the engine consumes.

Everything is in the H-Anim body (rest) frame: +Y up, the humanoid faces +Z, +X is the
humanoid's left. Coordinates are in the model's own units; `Body.metres_per_unit` converts.
In the rest pose every joint rotation is the identity, so a joint is fully described by its
centre and its parent.

A Segment is one piece of triangle geometry with one material. A rigid H-Anim segment has
`skin_joints`/`skin_weights` = None and moves with `joint`; a seamless-skin mesh carries up
to four (joint, weight) pairs per vertex.

Bodies read from glTF/VRM avatars (content/gltf) also carry what those files have and VRML
bodies do not: texture coordinates on a segment, a base-colour image on a material, colours
in linear light (`Material.linear`), an alpha mode, and morph targets (kept, not yet used).
These all default to "absent", so VRML bodies and their packs are unchanged.

`Body.lods` are its levels of detail (content/lod.py): coarser triangle lists over the same
vertices, for characters small on screen; empty until made (at pack time, or when first asked).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Texture:
    """A base-colour image as the file stores it (PNG, JPEG or WebP bytes: decoded on use)."""

    data: bytes = field(repr=False)
    mime: str  # "image/png", "image/jpeg" or "image/webp"
    name: str = ""
    repeat: bool = True  # glTF sampler wrap REPEAT (else clamped to the edge)


@dataclass
class Material:
    name: str = "default"
    diffuse: tuple[float, float, float] = (0.8, 0.8, 0.8)
    specular: tuple[float, float, float] = (0.0, 0.0, 0.0)
    emissive: tuple[float, float, float] = (0.0, 0.0, 0.0)
    ambient_intensity: float = 0.2
    shininess: float = 0.2
    transparency: float = 0.0
    # glTF / VRM materials: the colour is in linear light, multiplied by `texture` (sRGB)
    texture: Texture | None = None
    linear: bool = False
    alpha_mode: str = "OPAQUE"  # glTF's OPAQUE, MASK (cut at alpha_cutoff) or BLEND
    alpha_cutoff: float = 0.5


@dataclass
class Joint:
    name: str  # standard H-Anim 1.1 name (e.g. "HumanoidRoot", "l_shoulder")
    parent: int  # index into Body.joints, -1 for the root
    center: np.ndarray  # (3,) float64, body frame, model units
    source_name: str = ""  # the name as written in the source file, if it was mapped


@dataclass
class Segment:
    name: str
    joint: int  # index of the joint this segment is bound to
    material: int  # index into Body.materials
    positions: np.ndarray  # (V, 3) float32, body frame
    normals: np.ndarray  # (V, 3) float32, unit vertex normals
    triangles: np.ndarray  # (T, 3) uint32, counter-clockwise seen from outside
    face_normals: np.ndarray  # (T, 3) float32
    skin_joints: np.ndarray | None = None  # (V, 4) uint16 joint indices, or None if rigid
    skin_weights: np.ndarray | None = None  # (V, 4) float32 summing to 1, or None if rigid
    uvs: np.ndarray | None = None  # (V, 2) float32 texture coordinates (glTF's: v down)
    morph_targets: dict[str, np.ndarray] = field(default_factory=dict)  # name -> (V, 3) deltas


@dataclass
class Lod:
    """A level of detail: fewer triangles over the body's own vertices (content/lod.py)."""

    error: float  # model units: how far the level's surface may stray from the full mesh
    triangles: list[np.ndarray]  # per segment, (T', 3) uint32 into that segment's vertices


@dataclass(repr=False)
class Body:
    name: str
    joints: list[Joint]
    segments: list[Segment]
    materials: list[Material]
    metres_per_unit: float = 1.0
    provenance: dict[str, str] = field(default_factory=dict)
    lods: list[Lod] = field(default_factory=list)  # coarser levels, finest first

    def __repr__(self) -> str:
        """One line (the mesh is thousands): name, joints, triangles, height in metres."""
        triangles = sum(len(s.triangles) for s in self.segments)
        lo, hi = self.bounds()
        height = float(hi[1] - lo[1]) * self.metres_per_unit
        return (f"<{type(self).__name__} {self.name!r}: {len(self.joints)} joints, "
                f"{triangles:,} triangles, {height:.2f} m tall>")

    def joint_index(self, name: str) -> int:
        """The index of the joint named `name` (its H-Anim name, an alias such as an X3D-era
        `hanim_l_wrist`, or the name the source file gave it), so `body.joints[i]` is it.
        A KeyError says which joints the body has."""
        from snhc.content.names import standard_joint_name

        for wanted in (name, standard_joint_name(name)):
            for i, j in enumerate(self.joints):
                if wanted and wanted in (j.name, j.source_name):
                    return i
        names = ", ".join(j.name for j in self.joints[:8])
        more = ", ..." if len(self.joints) > 8 else ""
        raise KeyError(f"{self.name or 'the body'} has no joint {name!r} "
                       f"({len(self.joints)} joints: {names}{more})")

    @property
    def parents(self) -> np.ndarray:
        return np.array([j.parent for j in self.joints], dtype=np.int32)

    @property
    def centers(self) -> np.ndarray:
        return np.array([j.center for j in self.joints], dtype=np.float64).reshape(-1, 3)

    def bounds(self) -> np.ndarray:
        """(2, 3) min and max corner of all geometry (joint centres if there is none)."""
        pts = [s.positions for s in self.segments if len(s.positions)]
        allp = np.concatenate(pts) if pts else self.centers
        return np.stack([allp.min(axis=0), allp.max(axis=0)])

    def fit_scale(self) -> float:
        """Factor that scales the model to a 1.75 m tall figure (for framing on screen)."""
        lo, hi = self.bounds()
        height = float(hi[1] - lo[1]) * self.metres_per_unit
        return 1.75 / height if height > 0 else 1.0
