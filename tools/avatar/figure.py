"""The figure: a 1.75 m humanoid in a T-shirt, trousers and shoes, as H-Anim segments.

The skin is made of smooth closed surfaces authored in the global body frame inside the
Joint each piece moves with, as H-Anim requires; the right side mirrors the left.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from snhc.content.geometry import Mesh
from snhc.tools.avatar.skeleton import CENTRES
from snhc.tools.avatar.surfaces import ellipsoid, limb, loft, merge, mirrored

NAME = "snhc default avatar"
LICENCE = "MIT License. Authored by the snhc project (tools/make_avatar.py); free to use."


# --- the figure ------------------------------------------------------------------------------

MATERIALS = {  # name: diffuse, specular, shininess
    "skin": ((0.87, 0.67, 0.54), (0.12, 0.1, 0.09), 0.12),
    "hair": ((0.24, 0.15, 0.09), (0.1, 0.08, 0.06), 0.2),
    "eye_white": ((0.93, 0.92, 0.9), (0.3, 0.3, 0.3), 0.5),
    "iris": ((0.2, 0.13, 0.08), (0.4, 0.4, 0.4), 0.6),
    "lips": ((0.72, 0.4, 0.38), (0.15, 0.1, 0.1), 0.2),
    "shirt": ((0.22, 0.43, 0.68), (0.05, 0.05, 0.06), 0.08),
    "trousers": ((0.19, 0.21, 0.28), (0.04, 0.04, 0.05), 0.08),
    "shoes": ((0.16, 0.11, 0.08), (0.3, 0.28, 0.26), 0.35),
}

X, Y, Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)

# The torso as one loft along +Y: (y, centre x, centre -z, half width, half depth). The
# frame is (t, u, v) = (+Y, +X, -Z), so the depth offset is given along -Z.
TORSO = [
    (0.79, 0.0, 0.000, 0.100, 0.080),
    (0.84, 0.0, -0.004, 0.160, 0.105),
    (0.92, 0.0, -0.004, 0.176, 0.116),
    (1.00, 0.0, 0.000, 0.160, 0.108),
    (1.07, 0.0, 0.008, 0.142, 0.100),
    (1.14, 0.0, 0.008, 0.142, 0.102),
    (1.22, 0.0, 0.002, 0.150, 0.110),
    (1.30, 0.0, -0.004, 0.162, 0.120),
    (1.37, 0.0, -0.006, 0.172, 0.122),
    (1.43, 0.0, 0.000, 0.172, 0.112),
    (1.46, 0.0, 0.012, 0.160, 0.095),
    (1.49, 0.0, 0.025, 0.120, 0.070),
    (1.515, 0.0, 0.030, 0.065, 0.050),
]
# (segment, joint, lowest y, highest y) of each rigid torso piece
TORSO_PIECES = [
    ("pelvis", "sacroiliac", 0.79, 1.04),
    ("l5", "vl5", 1.04, 1.17),
    ("l1", "vl1", 1.17, 1.265),
    ("t10", "vt10", 1.265, 1.36),
    ("t6", "vt6", 1.36, 1.475),
    ("t1", "vt1", 1.475, 1.515),
]

# The head along +Y: (y, x, -z, half width, half depth).
HEAD = [
    (1.512, 0.0, -0.020, 0.022, 0.026),
    (1.525, 0.0, -0.018, 0.046, 0.052),
    (1.550, 0.0, -0.008, 0.062, 0.076),
    (1.590, 0.0, 0.018, 0.071, 0.090),
    (1.640, 0.0, 0.030, 0.077, 0.095),
    (1.690, 0.0, 0.034, 0.074, 0.093),
    (1.725, 0.0, 0.038, 0.060, 0.077),
    (1.745, 0.0, 0.042, 0.032, 0.042),
]

# The left shoe along +Z: (z, x, y, half width, half height); the sole lies on y = 0.
SHOE = [
    (-0.128, 0.080, 0.036, 0.026, 0.034),
    (-0.100, 0.080, 0.050, 0.040, 0.050),
    (-0.060, 0.080, 0.057, 0.043, 0.057),
    (-0.010, 0.082, 0.046, 0.045, 0.046),
    (0.040, 0.085, 0.034, 0.047, 0.034),
    (0.100, 0.089, 0.024, 0.046, 0.024),
    (0.140, 0.090, 0.019, 0.039, 0.019),
    (0.168, 0.090, 0.014, 0.022, 0.014),
]
SHOE_PIECES = [
    ("hindfoot", "ankle", -0.13, -0.025),
    ("midproximal", "subtalar", -0.025, 0.03),
    ("middistal", "midtarsal", 0.03, 0.078),
    ("forefoot", "metatarsal", 0.078, 0.17),
]

FINGERS = {"index": 1.0, "middle": 1.04, "ring": 0.97, "pinky": 0.84}  # radius factors
PHALANGES = ("proximal", "middle", "distal")


@dataclass
class Piece:
    """One H-Anim segment: its name, the joint it hangs from, its shapes and its sites."""

    name: str
    joint: str
    shapes: list[tuple[str, Mesh]]
    sites: tuple[str, ...] = ()


def c(name: str) -> np.ndarray:
    """The default centre of a joint or site."""
    return CENTRES[name]


def torso_pieces() -> list[Piece]:
    out = []
    for seg, joint, lo, hi in TORSO_PIECES:
        overlap = 0.0 if seg == "pelvis" else 0.02
        caps = (0.6 if seg == "pelvis" else 0.3, 0.3)
        mesh = loft(Y, X, TORSO, lo, hi, m=26, step=0.025, power=2.3, overlap=overlap,
                    caps=caps)
        out.append(Piece(seg, joint, [("trousers" if seg == "pelvis" else "shirt", mesh)]))
    return out


def head_pieces() -> list[Piece]:
    head = loft(Y, X, HEAD, 1.50, 1.76, m=28, step=0.014, power=2.0, caps=(0.6, 0.5))
    nose = ellipsoid((0.0, 1.6, 0.076), (0.0105, 0.016, 0.013), m=12, rows=8)
    ears = [ellipsoid((s * 0.076, 1.625, 0.0), (0.011, 0.028, 0.017), m=12, rows=8)
            for s in (1, -1)]
    hair = ellipsoid((0.0, 1.672, -0.042), (0.081, 0.095, 0.1), m=24, rows=12)
    brows = [ellipsoid((s * 0.03, 1.649, 0.058), (0.016, 0.0035, 0.006), m=10, rows=4)
             for s in (1, -1)]
    mouth = ellipsoid((0.0, 1.562, 0.078), (0.018, 0.0045, 0.008), m=12, rows=4)
    neck = limb((0.0, 1.49, -0.012), (0.0, 1.62, 0.004), [(0, 0.056, 0.052), (1, 0.053, 0.05)],
                m=20, rows=4, caps=(0.5, 0.5))
    return [
        Piece("c4", "vc4", [("skin", neck)]),
        Piece("skull", "skullbase", [("skin", merge([head, nose, *ears])),
                                     ("hair", merge([hair, *brows])), ("lips", mouth)]),
    ]


def left_eye() -> list[Piece]:
    x, y, z = c("l_eyeball_joint")
    white = ellipsoid((x, y, z + 0.004), (0.0115, 0.0085, 0.011), m=12, rows=8)
    iris = ellipsoid((x, y, z + 0.0145), (0.0055, 0.0055, 0.0025), m=10, rows=4)
    return [Piece("l_eyeball", "l_eyeball_joint", [("eye_white", white), ("iris", iris)])]


def left_arm() -> list[Piece]:
    sh, el, wr = c("l_shoulder"), c("l_elbow"), c("l_wrist")
    clavicle = limb((0.04, 1.48, -0.035), (0.16, 1.455, -0.035),
                    [(0, 0.032, 0.032), (1, 0.032, 0.038)], m=14, rows=4)
    scapula = ellipsoid((0.168, 1.447, -0.031), (0.058, 0.046, 0.058), m=16, rows=8)
    upper = limb(sh, el, [(-0.02, 0.047, 0.048), (0.25, 0.045, 0.047), (0.6, 0.040, 0.042),
                          (1.0, 0.036, 0.037)], m=18, rows=8)
    sleeve = limb(sh, el, [(-0.03, 0.053, 0.054), (0.2, 0.052, 0.053), (0.42, 0.05, 0.051)],
                  m=18, rows=4, caps=(1.0, 0.08))
    fore = limb(el, wr, [(0.0, 0.036, 0.039), (0.22, 0.038, 0.043), (0.65, 0.027, 0.034),
                         (1.0, 0.021, 0.029)], m=18, rows=8)
    # The palm hangs below the wrist. Its loft frame is (t, u, v) = (-Y, +X, +Z), so the keys
    # are (-y, x, z, half thickness, half width); it widens to the knuckles.
    mid = (c("l_index1")[2] + c("l_pinky1")[2]) / 2
    palm_keys = [
        (-0.862, wr[0], wr[2], 0.019, 0.028),
        (-0.840, 0.2025, mid - 0.004, 0.018, 0.038),
        (-0.795, 0.2025, mid, 0.016, 0.046),
        (-0.768, 0.2020, mid, 0.0135, 0.045),
    ]
    palm = loft((0.0, -1.0, 0.0), X, palm_keys, -0.862, -0.768, m=16, step=0.012, power=2.6,
                caps=(0.5, 0.4))
    pieces = [
        Piece("l_clavicle", "l_sternoclavicular", [("shirt", clavicle)]),
        Piece("l_scapula", "l_acromioclavicular", [("shirt", scapula)]),
        Piece("l_upperarm", "l_shoulder", [("skin", upper), ("shirt", sleeve)]),
        Piece("l_forearm", "l_elbow", [("skin", fore)]),
        Piece("l_hand", "l_wrist", [("skin", palm)]),
    ]
    return pieces + left_fingers()


def left_fingers() -> list[Piece]:
    out = []
    thumb = ["l_thumb1", "l_thumb2", "l_thumb3", "l_thumb_distal_tip"]
    radii = [(0.0135, 0.012), (0.0115, 0.0105), (0.0100, 0.0090)]
    for k, seg in enumerate(("metacarpal", "proximal", "distal")):
        a, b = c(thumb[k]), c(thumb[k + 1])
        r0, r1 = radii[k]
        tip = k == 2
        mesh = limb(a, b, [(0, r0, r0 * 0.9), (1.0 - (0.2 if tip else 0), r1, r1 * 0.85)],
                    m=8, rows=3, cap=2)
        sites = ("l_thumb_distal_tip",) if tip else ()
        out.append(Piece(f"l_thumb_{seg}", thumb[k], [("skin", mesh)], sites))
    for finger, scale in FINGERS.items():
        chain = [f"l_{finger}1", f"l_{finger}2", f"l_{finger}3", f"l_{finger}_distal_tip"]
        widths = [0.0098, 0.0088, 0.0080, 0.0072]
        for k, seg in enumerate(PHALANGES):
            a, b = c(chain[k]), c(chain[k + 1])
            tip = k == 2
            r0, r1 = widths[k] * scale, widths[k + 1] * scale
            end = 1.0 - (r1 / np.linalg.norm(b - a) if tip else 0.0)
            mesh = limb(a, b, [(0, r0, r0 * 0.92), (end, r1, r1 * 0.88)], m=8, rows=3, cap=2)
            sites = (chain[3],) if tip else ()
            out.append(Piece(f"l_{finger}_{seg}", chain[k], [("skin", mesh)], sites))
    return out


def left_leg() -> list[Piece]:
    hip, knee, ankle = c("l_hip"), c("l_knee"), c("l_ankle")
    # The thigh's top is a hemisphere centred on the hip joint: a ball that stays inside the
    # pelvis however the hip turns.
    thigh = limb(hip, knee, [(0.0, 0.087, 0.087), (0.3, 0.083, 0.085), (0.7, 0.066, 0.068),
                             (1.0, 0.057, 0.060)], m=20, rows=10)
    calf = limb(knee, ankle, [(0.0, 0.056, 0.058), (0.25, 0.058, 0.062), (0.6, 0.047, 0.049),
                              (0.94, 0.044, 0.046)], m=20, rows=8, caps=(1.0, 0.3))
    pieces = [Piece("l_thigh", "l_hip", [("trousers", thigh)]),
              Piece("l_calf", "l_knee", [("trousers", calf)])]
    for seg, joint, lo, hi in SHOE_PIECES:
        ends = (0.9 if seg == "hindfoot" else 0.3, 0.9 if seg == "forefoot" else 0.3)
        mesh = loft(Z, X, SHOE, lo, hi, m=14, step=0.02, power=2.6, overlap=0.012, caps=ends)
        pieces.append(Piece(f"l_{seg}", f"l_{joint}", [("shoes", mesh)]))
    return pieces


def mirror(piece: Piece) -> Piece:
    def swap(name: str) -> str:
        return "r_" + name[2:] if name.startswith("l_") else name

    shapes = [(mat, mirrored(mesh)) for mat, mesh in piece.shapes]
    return Piece(swap(piece.name), swap(piece.joint), shapes, tuple(map(swap, piece.sites)))


def figure() -> list[Piece]:
    """Every segment of the avatar."""
    left = left_eye() + left_arm() + left_leg()
    return torso_pieces() + head_pieces() + left + [mirror(p) for p in left]


