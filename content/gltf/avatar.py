"""A rigged glTF 2.0 / VRM humanoid as a Body: `load_avatar(path) -> Avatar` (docs/avatars.md).

1. The document and its skins (`document`, `rig`): the skeleton from the inverse bind
   matrices, bind space placed in the scene through the skin's root joint.
2. The humanoid (`humanoid`): which joints are which H-Anim joints; a synthetic `sacroiliac`
   at the root takes the pelvis (H-Anim's legs hang from it), joints with no H-Anim meaning
   (ends, twist, hair and spring bones) give their vertices to their nearest mapped ancestor.
3. The body frame: the rotation, a multiple of 90 degrees, that puts the hips-to-head axis on
   +Y and the right-to-left hip axis on +X (VRM 0.x models face -Z: a half turn about Y).
4. The rest pose (`repose`): limbs swung from the T/A bind pose onto the H-Anim default pose,
   the mesh re-posed by linear-blend skinning; then every rest rotation is the identity.
5. Geometry: every mesh primitive of a skinned mesh node (any node, any depth) becomes a
   segment with its material, texture coordinates and up to four weights; rigid meshes under
   a joint follow that joint; morph targets are kept (not used).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from snhc.content.diagnostics import Diagnostic
from snhc.content.geometry.mesh import face_normals, smooth_mesh
from snhc.content.gltf.document import Document
from snhc.content.gltf.humanoid import (
    ROOT,
    Mapping,
    default_skeleton,
    infer_root,
    map_joints,
    missing,
    name_spine,
)
from snhc.content.gltf.materials import read_materials, texture_coordinates, uv_transform
from snhc.content.gltf.repose import Repose, default_directions, repose
from snhc.content.gltf.rig import Nodes, Skin, read_skins, similarity
from snhc.content.model import Body, Joint, Material, Segment

SUFFIXES = (".glb", ".gltf", ".vrm")
INFLUENCES = 4  # weights kept per vertex (of up to 8 read), the largest, renormalised
TRIANGLES, STRIP, FAN = 4, 5, 6


@dataclass
class Avatar:
    """The body and what loading it found (`report()` is what `snhc info` prints)."""

    body: Body
    mapping: str  # "VRM 0.x humanoid", "Mixamo names", ...
    mapped: dict[str, str]  # source joint name -> H-Anim joint
    merged: dict[str, str]  # source joint with no H-Anim meaning -> the joint that took it
    added: list[str]  # joints snhc made (sacroiliac)
    turned: str  # how the file's frame was turned into the body frame ("" if not)
    scale: float  # bind-space units -> metres
    swings: dict[str, float]  # degrees each limb was swung onto the default pose
    bind_centres: np.ndarray  # (J, 3) the joints as bound (body frame), before the re-pose
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def report(self) -> list[str]:
        lines = [f"rig        {self.mapping}: {len(self.mapped)} joints mapped"
                 + (f", {len(self.merged)} merged into their parents" if self.merged else "")
                 + (f", {', '.join(self.added)} added" if self.added else "")]
        if self.merged:
            lines.append("merged     " + ", ".join(f"{s}->{h}" for s, h in self.merged.items()))
        lines.append(f"frame      {self.turned or 'as stored (+Y up, facing +Z)'}; bind space "
                     f"x {self.scale:g} = metres")
        if self.swings:
            lines.append("rest pose  " + ", ".join(f"{j} {d:.0f} deg" for j, d in
                                                   self.swings.items()))
        return lines


def load_avatar(path: str | Path) -> Avatar:
    """Read a .glb, .gltf or .vrm humanoid avatar (module docstring). A file that breaks the
    format is one SnhcError line, however it breaks it."""
    doc = Document(path)
    doc.check_extensions()
    try:
        nodes = Nodes.read(doc)
        skins = read_skins(doc, nodes)
        if not skins:
            raise doc.error("has no skin: not a rigged avatar (snhc animates a skinned "
                            "humanoid; a static model has no joints to move)")
        return _Builder(doc, nodes, skins).build()
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
        # a value of the wrong JSON type or shape somewhere the checks above do not look
        raise doc.error(f"a malformed glTF document ({type(exc).__name__}: {exc})") from None


class _Builder:
    """The steps of the module docstring, on one file."""

    def __init__(self, doc: Document, nodes: Nodes, skins: list[Skin]) -> None:
        self.doc, self.nodes, self.skins = doc, nodes, skins
        self.diagnostics: list[Diagnostic] = []
        candidates = sorted({j for s in skins for j in s.joints})
        self.mapping = map_joints(doc, nodes.names, candidates)
        infer_root(self.mapping, nodes.parents, candidates)
        self._check_humanoid(candidates)
        root = self._role(ROOT)
        assert root is not None, "checked: a humanoid has a root"
        self.root_node: int = root
        self.scene = self._bind_positions(candidates)
        self.frame, self.turned = self._frame()

    def _warn(self, code: str, message: str) -> None:
        self.diagnostics.append(Diagnostic(code, message, self.doc.source))

    # -- the skeleton -------------------------------------------------------------------------
    def _check_humanoid(self, candidates: list[int]) -> None:
        lacking = missing(self.mapping)
        if len(lacking) == len(missing(Mapping("", {}))):
            shown = ", ".join(self.nodes.names[c] for c in candidates[:6])
            raise self.doc.error(f"no humanoid rig: none of its {len(candidates)} joint names "
                                 f"({shown}, ...) is one snhc knows (VRM, Mixamo, Ready Player "
                                 "Me, Unreal, Blender, KayKit, Quaternius, CesiumMan, H-Anim)")
        if lacking:
            raise self.doc.error(f"not a whole humanoid rig ({self.mapping.source}): no "
                                 f"{', '.join(lacking)} (snhc needs the hips and each arm's "
                                 "and leg's three joints)")

    def _bind_positions(self, candidates: list[int]) -> dict[int, np.ndarray]:
        """Each joint node's bind position in scene coordinates (several skins: their mean)."""
        found: dict[int, list[np.ndarray]] = {}
        for skin in self.skins:
            for node, m in zip(skin.joints, skin.bind_world(), strict=True):
                found.setdefault(node, []).append(m[:3, 3])
        out = {}
        for node, points in found.items():
            out[node] = np.mean(points, axis=0)
            spread = float(np.ptp(np.array(points), axis=0).max()) if len(points) > 1 else 0.0
            if spread > 1e-3 * self._height_hint():
                self._warn("gltf/skins-disagree", f"{self.nodes.names[node]}: its skins bind "
                           f"it {spread:.3g} apart; their mean is used")
        for node in self.mapping.joints:
            out.setdefault(node, self.nodes.world[node][:3, 3])
        for node in candidates:
            out.setdefault(node, self.nodes.world[node][:3, 3])
        return out

    def _height_hint(self) -> float:
        m = self.skins[0].bind_world()[:, :3, 3]
        return float(np.ptp(m, axis=0).max()) or 1.0

    def _role(self, name: str) -> int | None:
        return next((n for n, r in self.mapping.joints.items() if r == name), None)

    def _frame(self) -> tuple[np.ndarray, str]:
        """The 3x3 rotation (a signed axis permutation) from scene to body frame."""
        def at(name: str) -> np.ndarray:
            node = self._role(name)
            assert node is not None
            return self.scene[node]

        head = self._role("skullbase")
        up = (self.scene[head] if head is not None else at("l_shoulder") / 2 +
              at("r_shoulder") / 2) - at(ROOT)
        left = at("l_hip") - at("r_hip")
        if np.linalg.norm(up) < 1e-9:
            raise self.doc.error("its hips and head are bound at one point: no up to stand on")
        up = up / np.linalg.norm(up)
        left = left - up * (left @ up)
        if float(np.linalg.norm(left)) < 1e-9 * (float(np.linalg.norm(at("l_hip"))) + 1e-9):
            raise self.doc.error("its hips are bound on its up axis: no left and right")
        left = left / np.linalg.norm(left)
        rows = np.stack([left, up, np.cross(left, up)])  # scene -> body (left, up, forward)
        snapped = np.zeros((3, 3))
        for r in range(3):
            k = int(np.argmax(np.abs(rows[r])))
            snapped[r, k] = np.sign(rows[r, k])
        if abs(np.linalg.det(snapped) - 1) > 1e-9 or np.abs(snapped.sum(axis=0)).max() > 1:
            snapped = rows
        return snapped, _describe(snapped)

    # -- the body -----------------------------------------------------------------------------
    def build(self) -> Avatar:
        nodes, mapping = self.nodes, self.mapping
        body_pos = {n: self.frame @ p for n, p in self.scene.items()}
        chain = sorted(mapping.joints, key=lambda n: (len(nodes.ancestors(n)), n))
        name_spine(mapping, {n: float(p[1]) for n, p in body_pos.items()}, chain)
        order = self._joint_order()
        names = [mapping.joints[n] for n in order]
        parents = [self._mapped_parent(n, order) for n in order]
        centres = np.array([body_pos[n] for n in order])
        centres, added = _add_joints(names, parents, centres)
        self.body_index = {n: i for i, n in enumerate(order)}
        self.pelvis = names.index("sacroiliac")
        sites = {self.body_index[n]: body_pos[s] for n, s in self._sites(order).items()}
        self.rest = repose(names, np.array(parents), centres, sites,
                           default_directions(default_skeleton()))
        posed = np.einsum("jab,jb->ja", self.rest.world[:, :3, :3], centres) + \
            self.rest.world[:, :3, 3]
        joints = [Joint(names[i], parents[i], posed[i].astype(np.float64),
                        source_name=nodes.names[order[i]] if i < len(order) else "")
                  for i in range(len(names))]
        materials = read_materials(self.doc)
        segments = self._segments(len(materials))
        if any(s.material == len(materials) for s in segments):  # glTF's default material
            materials.append(Material(name="default", diffuse=(1.0, 1.0, 1.0), linear=True))
        if not segments:
            raise self.doc.error("has a skeleton but no triangles bound to it")
        body = Body(self._name(), joints, segments, materials, 1.0, self._provenance())
        scale = similarity(self.skins[0].to_scene)[0]
        merged = {nodes.names[n]: names[self._fold(n)] for s in self.skins for n in s.joints
                  if n not in mapping.joints}
        mapped = {nodes.names[n]: mapping.joints[n] for n in order}
        return Avatar(body, mapping.source, mapped, merged, added, self.turned, scale,
                      self.rest.swing_degrees, centres, self.diagnostics)

    def _joint_order(self) -> list[int]:
        """Mapped nodes, the root first, then depth first in node order."""
        mapped = set(self.mapping.joints)
        out: list[int] = []

        def walk(n: int) -> None:
            if n in mapped:
                out.append(n)
            for c in np.flatnonzero(self.nodes.parents == n):
                walk(int(c))

        walk(self.root_node)
        out += sorted(mapped - set(out))  # mapped joints outside the root's tree
        return out

    def _mapped_parent(self, node: int, order: list[int]) -> int:
        if self.mapping.joints[node] == ROOT:
            return -1
        for a in self.nodes.ancestors(node):
            if a in self.mapping.joints and a in order:
                return order.index(a)
        return order.index(self.root_node)

    def _sites(self, order: list[int]) -> dict[int, int]:
        """Mapped joint -> an unmapped child joint node (its bone's end), where it has one."""
        out = {}
        for n in order:
            ends = [int(c) for c in np.flatnonzero(self.nodes.parents == n)
                    if int(c) not in self.mapping.joints and int(c) in self.scene]
            if ends:
                out[n] = max(ends, key=lambda c: np.linalg.norm(self.scene[c] - self.scene[n]))
        return out

    def _fold(self, node: int) -> int:
        """The body joint that takes a skin joint's vertices (module docstring, step 2)."""
        index = self.body_index.get(node)
        if index is None:
            index = next((self.body_index[a] for a in self.nodes.ancestors(node)
                          if a in self.body_index), self.body_index[self.root_node])
        return self.pelvis if index == self.body_index[self.root_node] else index

    # -- geometry -----------------------------------------------------------------------------
    def _segments(self, default_material: int) -> list[Segment]:
        out: list[Segment] = []
        for n, node in enumerate(self.doc.list("nodes")):
            if "mesh" not in node:
                continue
            mesh = self.doc.item("meshes", node["mesh"], f"nodes[{n}].mesh")
            placed = self._placement(n, node)
            if placed is None:
                self._warn("gltf/unbound-mesh", f"mesh {mesh.get('name') or node['mesh']} "
                           f"(node {self.nodes.names[n]}) is not bound to the skeleton: left "
                           "out")
                continue
            names = (mesh.get("extras") or {}).get("targetNames") or []
            label = mesh.get("name") or f"mesh{node['mesh']}"
            for p, prim in enumerate(mesh.get("primitives", []) or []):
                seg = self._primitive(prim, placed, default_material, names, f"{label}.{p}")
                if seg is not None:
                    out.append(seg)
        return out

    def _placement(self, n: int, node: dict[str, Any]) -> tuple | None:
        """(bind -> body 4x4, skin or None, rigid body joint) for a mesh node."""
        frame = np.eye(4)
        frame[:3, :3] = self.frame
        if "skin" in node:
            self.doc.item("skins", node["skin"], f"nodes[{n}].skin")
            skin = self.skins[node["skin"]]
            return frame @ skin.to_scene, skin, None
        joint = next((a for a in [n, *self.nodes.ancestors(n)] if a in self.scene), None)
        if joint is None:
            return None
        # the mesh keeps its rest offset from the joint, placed at the joint's bind transform
        bind = next((s.bind_world()[s.joints.index(joint)] for s in self.skins
                     if joint in s.joints), self.nodes.world[joint])
        offset = np.linalg.inv(self.nodes.world[joint]) @ self.nodes.world[n]
        return frame @ bind @ offset, None, self._fold(joint)

    def _primitive(self, prim: dict[str, Any], placed: tuple, default_material: int,
                   target_names: list[str], name: str) -> Segment | None:
        doc = self.doc
        to_body, skin, rigid = placed
        attributes = prim.get("attributes", {})
        if "POSITION" not in attributes:
            raise doc.error(f"mesh primitive {name} has no POSITION")
        mode = prim.get("mode", TRIANGLES)
        if mode not in (TRIANGLES, STRIP, FAN):
            self._warn("gltf/primitive-mode", f"mesh primitive {name}: mode {mode} (points or "
                       "lines) left out")
            return None
        local = doc.accessor(attributes["POSITION"], f"{name} POSITION").astype(np.float64)
        count = len(local)
        triangles = _triangles(doc, prim, count, mode, name)
        linear = to_body[:3, :3]
        positions = local @ linear.T + to_body[:3, 3]
        if np.linalg.det(linear) < 0:  # a mirroring transform turns the winding over
            triangles = triangles[:, ::-1].copy()
        if "NORMAL" in attributes:
            normals = doc.accessor(attributes["NORMAL"], f"{name} NORMAL").astype(np.float64)
            normals = normals @ np.linalg.inv(linear)  # the inverse transpose, row vectors
        else:
            normals = smooth_mesh(positions, triangles).normals
        joints, weights = self._weights(attributes, skin, rigid, count, name)
        rest: Repose = self.rest
        positions = rest.apply(positions, joints, weights)
        normals = rest.rotate(normals, joints, weights)
        material = prim.get("material", default_material)
        spec = doc.item("materials", material) if material != default_material else None
        uv_set, info = texture_coordinates(spec)
        uvs = None
        if f"TEXCOORD_{uv_set}" in attributes:
            raw = doc.accessor(attributes[f"TEXCOORD_{uv_set}"], f"{name} TEXCOORD_{uv_set}")
            uvs = uv_transform(info, raw.astype(np.float64)).astype(np.float32)
        morphs = {}
        for k, target in enumerate(prim.get("targets", []) or []):
            if "POSITION" in target:
                delta = doc.accessor(target["POSITION"], f"{name} target {k}") @ linear.T
                key = str(target_names[k]) if k < len(target_names) else f"target{k}"
                morphs[key] = rest.rotate(delta, joints, weights, normalise=False).astype(
                    np.float32)
        return Segment(name=name, joint=self.pelvis if rigid is None else rigid,
                       material=int(material),
                       positions=positions.astype(np.float32),
                       normals=normals.astype(np.float32),
                       triangles=triangles.astype(np.uint32),
                       face_normals=face_normals(positions, triangles).astype(np.float32),
                       skin_joints=None if skin is None else joints.astype(np.uint16),
                       skin_weights=None if skin is None else weights.astype(np.float32),
                       uvs=uvs, morph_targets=morphs)

    def _weights(self, attributes: dict[str, Any], skin: Skin | None, rigid: int | None,
                 count: int, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(V, 4) body joints and weights: up to 8 influences read, folded onto the body's
        joints, the 4 largest kept and renormalised."""
        if skin is None:
            joints = np.zeros((count, INFLUENCES), dtype=np.int64)
            joints[:, 0] = int(rigid or 0)
            weights = np.zeros((count, INFLUENCES))
            weights[:, 0] = 1.0
            return joints, weights
        fold = np.array([self._fold(node) for node in skin.joints])
        dense = np.zeros((count, len(self.rest.world)), dtype=np.float32)
        rows = np.arange(count)
        for k in (0, 1):
            if f"JOINTS_{k}" not in attributes or f"WEIGHTS_{k}" not in attributes:
                continue
            j = self.doc.accessor(attributes[f"JOINTS_{k}"], f"{name} JOINTS_{k}")
            w = self.doc.accessor(attributes[f"WEIGHTS_{k}"], f"{name} WEIGHTS_{k}")
            if j.shape != (count, 4) or w.shape != (count, 4):
                raise self.doc.error(f"mesh primitive {name}: JOINTS_{k}/WEIGHTS_{k} are not "
                                     f"{count} VEC4s")
            if len(j) and int(j.max()) >= len(fold):
                raise self.doc.error(f"mesh primitive {name}: a joint index past the skin's "
                                     f"{len(fold)} joints")
            for c in range(4):
                np.add.at(dense, (rows, fold[j[:, c].astype(np.intp)]),
                          np.maximum(w[:, c].astype(np.float32), 0.0))
        top = np.argsort(-dense, axis=1, kind="stable")[:, :INFLUENCES]
        weights = np.take_along_axis(dense, top, axis=1).astype(np.float64)
        total = weights.sum(axis=1, keepdims=True)
        lost = int((total[:, 0] <= 0).sum())
        if lost:
            self._warn("gltf/no-weights", f"mesh primitive {name}: {lost} vertices without "
                       "weights follow the pelvis")
        weights = np.where(total > 0, weights / np.where(total > 0, total, 1.0), [1, 0, 0, 0])
        top = np.where(total > 0, top, self.pelvis)
        return np.where(weights > 0, top, top[:, :1]), weights

    # -- what the file says about itself -------------------------------------------------------
    def _vrm_meta(self) -> dict[str, Any]:
        ext = self.doc.extensions
        meta = (ext.get("VRMC_vrm") or {}).get("meta") or (ext.get("VRM") or {}).get("meta")
        return meta if isinstance(meta, dict) else {}

    def _name(self) -> str:
        title = self._vrm_meta().get("title") or self._vrm_meta().get("name")
        return str(title or self.doc.path.stem)

    def _provenance(self) -> dict[str, str]:
        meta, asset = self._vrm_meta(), self.doc.json.get("asset", {})
        authors = meta.get("authors") or meta.get("author") or ""
        out = {"source": self.doc.path.name, "format": "glTF 2.0"
               + (" / VRM" if meta else ""),
               "title": str(meta.get("title") or meta.get("name") or ""),
               "author": ", ".join(map(str, authors)) if isinstance(authors, list) else
               str(authors),
               "copyright": str(asset.get("copyright") or meta.get("copyrightInformation")
                                or ""),
               "license": str(meta.get("licenseUrl") or meta.get("licenseName")
                              or meta.get("otherLicenseUrl") or ""),
               "generator": str(asset.get("generator") or "")}
        return {k: v for k, v in out.items() if v}


def _add_joints(names: list[str], parents: list[int], centres: np.ndarray
                ) -> tuple[np.ndarray, list[str]]:
    """The joints snhc adds to a rig, in place in `names`/`parents`: a sacroiliac at the root
    (H-Anim hangs the pelvis and the legs from it) and, for a rig without a neck, vc7 at the
    head joint (else the fold rule would give neck BAPs to the torso, which carries the arms).
    Returns the centres with theirs, and their names."""
    added = []
    if "sacroiliac" not in names:
        root = names.index(ROOT)
        names.append("sacroiliac")
        parents.append(root)
        centres = np.vstack([centres, centres[root]])
        for leg in ("l_hip", "r_hip"):
            if parents[names.index(leg)] == root:
                parents[names.index(leg)] = len(names) - 1
        added.append("sacroiliac")
    if "skullbase" in names and not any(n.startswith("vc") for n in names):
        head = names.index("skullbase")
        names.append("vc7")
        parents.append(parents[head])
        centres = np.vstack([centres, centres[head]])
        parents[head] = len(names) - 1
        added.append("vc7")
    return centres, added


def _triangles(doc: Document, prim: dict[str, Any], count: int, mode: int,
               name: str) -> np.ndarray:
    if "indices" in prim:
        index = doc.accessor(prim["indices"], f"{name} indices").astype(np.int64).reshape(-1)
        if len(index) and (index.min() < 0 or index.max() >= count):
            raise doc.error(f"mesh primitive {name}: an index past its {count} vertices")
    else:
        index = np.arange(count, dtype=np.int64)
    if mode == TRIANGLES:
        return index[: len(index) // 3 * 3].reshape(-1, 3)
    k = np.arange(max(len(index) - 2, 0))
    if mode == FAN:
        return np.stack([np.full_like(k, index[0]), index[k + 1], index[k + 2]], axis=1)
    tri = np.stack([index[k], index[k + 1], index[k + 2]], axis=1)
    tri[1::2] = tri[1::2][:, [1, 0, 2]]  # a strip alternates its winding
    return tri


def _describe(rotation: np.ndarray) -> str:
    """A few words for the scene -> body rotation."""
    if np.allclose(rotation, np.eye(3)):
        return ""
    if np.allclose(rotation, np.diag([-1.0, 1.0, -1.0])):
        return "turned a half turn about +Y (it faced -Z)"
    axes = ["+X", "+Y", "+Z"]
    parts = []
    for r, label in enumerate(("left", "up", "forward")):
        k = int(np.argmax(np.abs(rotation[r])))
        sign = "-" if rotation[r, k] < 0 else "+"
        parts.append(f"{label} was {sign}{axes[k][1]}")
    return "turned into the body frame (" + ", ".join(parts) + ")"


def is_avatar_file(path: str | Path) -> bool:
    return str(path).lower().endswith(SUFFIXES)
