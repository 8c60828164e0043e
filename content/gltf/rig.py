"""The node tree and the skins of a glTF file: rest transforms, and where each joint was bound.

glTF skins a vertex as sum(w * G_joint * IBM_joint) * v, with G a joint node's world matrix and
IBM its inverse bind matrix; the mesh node's own transform is not used (the validator's
NODE_SKINNED_MESH_NON_ROOT / _LOCAL_TRANSFORMS warnings). The stored vertices therefore lie in
each skin's *bind space*, where joint j sits at IBM_j^-1. That bind pose is what this module
reads the skeleton from: the nodes' own rest TRS may be a different pose (an exporter's last
animation frame) and is used only to place bind space in the scene, through the skeleton's
root joint: bind space -> scene = G_root(rest) * IBM_root. That transform carries the node
scales (Mixamo's 0.01 armature, Quaternius' joints scaled 100 over vertices stored in 1/100)
and axis changes (CesiumMan's Z_UP node).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from snhc.content.gltf.document import Document


def _trs(node: dict, doc: Document, index: int) -> np.ndarray:
    """A node's local 4x4 matrix from `matrix` (column-major) or translation/rotation/scale."""
    try:
        if "matrix" in node:
            m = np.asarray(node["matrix"], dtype=np.float64).reshape(4, 4).T
        else:
            t = np.asarray(node.get("translation", (0, 0, 0)), dtype=np.float64).reshape(3)
            x, y, z, w = np.asarray(node.get("rotation", (0, 0, 0, 1)), dtype=np.float64
                                    ).reshape(4)
            s = np.asarray(node.get("scale", (1, 1, 1)), dtype=np.float64).reshape(3)
            n = np.sqrt(x * x + y * y + z * z + w * w) or 1.0
            x, y, z, w = x / n, y / n, z / n, w / n
            r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                          [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                          [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
            m = np.eye(4)
            m[:3, :3] = r * s
            m[:3, 3] = t
    except (TypeError, ValueError):
        raise doc.error(f"nodes[{index}] has a malformed transform") from None
    if not np.isfinite(m).all():
        raise doc.error(f"nodes[{index}] has a transform that is not finite")
    return m


@dataclass
class Nodes:
    """Every node's name, parent (-1: a root), local and world rest matrices."""

    names: list[str]
    parents: np.ndarray  # (N,) int
    local: np.ndarray  # (N, 4, 4)
    world: np.ndarray  # (N, 4, 4)

    @classmethod
    def read(cls, doc: Document) -> Nodes:
        nodes = doc.list("nodes")
        parents = np.full(len(nodes), -1, dtype=np.int64)
        for i, node in enumerate(nodes):
            for child in node.get("children", []) or []:
                doc.item("nodes", child, f"a child of nodes[{i}]")
                if parents[child] >= 0 or child == i:
                    raise doc.error(f"nodes[{child}] has two parents (the node tree is not "
                                    "a tree)")
                parents[child] = i
        local = np.stack([_trs(n, doc, i) for i, n in enumerate(nodes)]) if nodes else \
            np.zeros((0, 4, 4))
        world = np.empty_like(local)
        for i in _topological(parents, doc):
            world[i] = local[i] if parents[i] < 0 else world[parents[i]] @ local[i]
        names = [str(n.get("name") or f"node{i}") for i, n in enumerate(nodes)]
        return cls(names, parents, local, world)

    def ancestors(self, index: int) -> list[int]:
        """The node's parent, grandparent, ... up to its root."""
        return ancestors(self.parents, index)


def ancestors(parents: np.ndarray, index: int) -> list[int]:
    """Node `index`'s parent, grandparent, ... up to its root, in a tree of `parents`."""
    out = []
    index = int(parents[index])
    while index >= 0:
        out.append(index)
        index = int(parents[index])
    return out


def _topological(parents: np.ndarray, doc: Document) -> list[int]:
    """Node indices with every parent before its children; a cycle is refused."""
    order, state = [], np.zeros(len(parents), dtype=np.int8)  # 0 new, 1 on the path, 2 done
    for start in range(len(parents)):
        path, j = [], start
        while j >= 0 and state[j] == 0:
            state[j] = 1
            path.append(j)
            j = int(parents[j])
        if j >= 0 and state[j] == 1:
            raise doc.error(f"the node tree has a cycle through nodes[{j}]")
        for k in reversed(path):
            state[k] = 2
            order.append(k)
    return order


@dataclass
class Skin:
    """One skin: its joint nodes, their inverse bind matrices, and bind space -> scene."""

    index: int
    joints: list[int]  # node indices, in the skin's order (JOINTS_n index into this)
    inverse_bind: np.ndarray  # (K, 4, 4)
    to_scene: np.ndarray  # (4, 4): bind space -> scene (world) coordinates
    root: int  # the skin's topmost joint node

    def bind_world(self) -> np.ndarray:
        """(K, 4, 4) each joint's bind transform in scene coordinates."""
        return self.to_scene @ np.linalg.inv(self.inverse_bind)


def read_skins(doc: Document, nodes: Nodes) -> list[Skin]:
    skins = []
    for s, spec in enumerate(doc.list("skins")):
        joints = spec.get("joints")
        if not isinstance(joints, list) or not joints:
            raise doc.error(f"skins[{s}] has no joints")
        for j in joints:
            doc.item("nodes", j, f"a joint of skins[{s}]")
        if "inverseBindMatrices" in spec:
            ibm = doc.accessor(spec["inverseBindMatrices"], f"skins[{s}].inverseBindMatrices")
            if ibm.shape != (len(joints), 16):
                raise doc.error(f"skins[{s}]: {len(ibm)} inverse bind matrices for "
                                f"{len(joints)} joints")
            ibm = ibm.astype(np.float64).reshape(-1, 4, 4).transpose(0, 2, 1)
        else:
            ibm = np.broadcast_to(np.eye(4), (len(joints), 4, 4)).copy()
        if not np.isfinite(ibm).all() or (abs(np.linalg.det(ibm[:, :3, :3])) < 1e-30).any():
            raise doc.error(f"skins[{s}]: an inverse bind matrix is not finite or not "
                            "invertible")
        members = set(joints)
        root = next(j for j in joints if not members & set(nodes.ancestors(j)))
        k = joints.index(root)
        to_scene = nodes.world[root] @ ibm[k]
        skins.append(Skin(s, list(joints), ibm, to_scene, root))
    return skins


def similarity(m: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """(uniform scale, rotation 3x3, translation) of a 4x4 transform; the rotation is the
    nearest one (polar decomposition) if the matrix shears or scales unevenly."""
    linear = m[:3, :3]
    scale = float(abs(np.linalg.det(linear)) ** (1.0 / 3.0))
    u, _, vt = np.linalg.svd(linear / scale)
    rotation = u @ vt
    if np.linalg.det(rotation) < 0:  # a mirror: keep it a rotation, the caller warns
        rotation = u @ np.diag([1.0, 1.0, -1.0]) @ vt
    return scale, rotation, m[:3, 3].copy()
