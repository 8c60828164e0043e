"""Bodies built from boxes for the renderer tests, with known geometry and colours."""

from __future__ import annotations

import numpy as np

from snhc.content.model import Body, Joint, Material, Segment

# Unit-cube faces: (outward normal, 4 corners counter-clockwise seen from outside)
_FACES = [
    ((1, 0, 0), [(1, -1, -1), (1, 1, -1), (1, 1, 1), (1, -1, 1)]),
    ((-1, 0, 0), [(-1, -1, 1), (-1, 1, 1), (-1, 1, -1), (-1, -1, -1)]),
    ((0, 1, 0), [(-1, 1, -1), (-1, 1, 1), (1, 1, 1), (1, 1, -1)]),
    ((0, -1, 0), [(-1, -1, 1), (-1, -1, -1), (1, -1, -1), (1, -1, 1)]),
    ((0, 0, 1), [(-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]),
    ((0, 0, -1), [(1, -1, -1), (-1, -1, -1), (-1, 1, -1), (1, 1, -1)]),
]

RED, GREEN, BLUE = 0, 1, 2  # material indices
MATERIALS = [
    Material("red", diffuse=(0.9, 0.1, 0.1)),
    Material("green", diffuse=(0.1, 0.9, 0.1)),
    Material("blue", diffuse=(0.1, 0.1, 0.9)),
]

# joint name, parent name, centre (metres; +Y up, faces +Z, +X = the humanoid's left)
JOINTS = [
    ("HumanoidRoot", None, (0.0, 0.9, 0.0)),
    ("l_hip", "HumanoidRoot", (0.1, 0.88, 0.0)),
    ("r_hip", "HumanoidRoot", (-0.1, 0.88, 0.0)),
    ("vl1", "HumanoidRoot", (0.0, 1.1, 0.0)),
    ("l_shoulder", "vl1", (0.25, 1.42, 0.0)),
    ("l_elbow", "l_shoulder", (0.25, 1.1, 0.0)),
    ("r_shoulder", "vl1", (-0.25, 1.42, 0.0)),
    ("skullbase", "vl1", (0.0, 1.5, 0.0)),
]

# segment name, joint, material, box min, box max
BOXES = [
    ("l_thigh", "l_hip", RED, (0.04, 0.0, -0.06), (0.16, 0.86, 0.06)),
    ("r_thigh", "r_hip", RED, (-0.16, 0.0, -0.06), (-0.04, 0.86, 0.06)),
    ("torso", "vl1", RED, (-0.18, 0.86, -0.1), (0.18, 1.46, 0.1)),
    ("l_upperarm", "l_shoulder", GREEN, (0.21, 1.1, -0.04), (0.29, 1.44, 0.04)),
    ("l_forearm", "l_elbow", GREEN, (0.21, 0.76, -0.04), (0.29, 1.1, 0.04)),
    ("r_upperarm", "r_shoulder", BLUE, (-0.29, 0.76, -0.04), (-0.21, 1.44, 0.04)),
    ("skull", "skullbase", RED, (-0.1, 1.5, -0.1), (0.1, 1.75, 0.1)),
]


def box_segment(name: str, joint: int, material: int, lo, hi) -> Segment:
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    centre, half = (lo + hi) / 2, (hi - lo) / 2
    positions, normals, triangles, face_normals = [], [], [], []
    for normal, corners in _FACES:
        base = len(positions)
        positions += [centre + half * np.array(c) for c in corners]
        normals += [normal] * 4
        triangles += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
        face_normals += [normal] * 2
    return Segment(
        name=name, joint=joint, material=material,
        positions=np.array(positions, np.float32), normals=np.array(normals, np.float32),
        triangles=np.array(triangles, np.uint32), face_normals=np.array(face_normals, np.float32),
    )


def box_humanoid() -> Body:
    """A 1.75 m humanoid of boxes: red body, GREEN left arm (two segments), BLUE right arm."""
    names = [j[0] for j in JOINTS]
    joints = [Joint(n, names.index(p) if p else -1, np.array(c, np.float64))
              for n, p, c in JOINTS]
    segments = [box_segment(n, names.index(j), m, lo, hi) for n, j, m, lo, hi in BOXES]
    return Body("boxman", joints, segments, list(MATERIALS))


def box_corners(body: Body, joints: list[str] | None = None) -> np.ndarray:
    """(K, 3) corners of the body's boxes (of those bound to `joints` if given)."""
    keep = None if joints is None else {body.joint_index(n) for n in joints}
    pts = [s.positions for s in body.segments if keep is None or s.joint in keep]
    return np.concatenate(pts).astype(np.float64)


def rotation_about(center, axis: str, degrees: float) -> np.ndarray:
    """The (4, 4) matrix of a rotation by `degrees` about a body axis through `center`."""
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    m = np.eye(4)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    t = np.eye(4)
    t[:3, 3] = center
    t_inv = np.eye(4)
    t_inv[:3, 3] = -np.asarray(center)
    return t @ m @ t_inv


def rest_palettes(body: Body, n: int = 1) -> np.ndarray:
    return np.tile(np.eye(4, dtype=np.float32), (n, len(body.joints), 1, 1))
