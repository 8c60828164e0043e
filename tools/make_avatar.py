"""Author the project's own default avatar and build its content pack.

`python -m snhc.tools.make_avatar` writes `content/default/avatar.wrl`, an H-Anim 1.1 humanoid as a
VRML 2.0 file (the Humanoid, Joint, Segment and Site PROTOs are declared in the file), then
converts it with the same pipeline as any other model (`content.convert.convert`) into the
pack `content/default/avatar`.

The skeleton is every H-Anim 1.1 joint that MPEG-4 BAPs drive, plus the eyeballs and the ten
finger/thumb tip sites, at the H-Anim default joint centres (M. Beitler's table from Badler's
anthropometry, as reproduced by Greta's skeleton and the Web3D LOA3 example; encoded below).
The skin is made of smooth closed surfaces (lofts of superellipses, tapered capsules,
ellipsoids) authored in the global body frame inside the Joint each piece moves with, as
H-Anim requires: a 1.75 m figure in a T-shirt, trousers and shoes.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from snhc.content.model import Body, Joint, Material, Segment

HERE = Path(__file__).resolve().parent.parent
WRL_PATH = HERE / "content" / "default" / "avatar.wrl"
PACK_PATH = HERE / "content" / "default" / "avatar"

NAME = "snhc default avatar"
LICENCE = "MIT License. Authored by the snhc project (tools/make_avatar.py); free to use."

# H-Anim 1.1 default joint centres in metres (body frame: +Y up, facing +Z, +X = left).
# name, parent ("-" for the root), x y z; "site" marks an end point rather than a joint.
HANIM_DEFAULT_CENTRES = """
HumanoidRoot         -                    0.0000 0.8240  0.0277
sacroiliac           HumanoidRoot         0.0000 0.9149  0.0016
vl5                  HumanoidRoot         0.0000 1.0568 -0.0776
vl4                  vl5                  0.0000 1.0925 -0.0787
vl3                  vl4                  0.0000 1.1276 -0.0796
vl2                  vl3                  0.0000 1.1546 -0.0800
vl1                  vl2                  0.0000 1.1912 -0.0805
vt12                 vl1                  0.0000 1.2278 -0.0808
vt11                 vt12                 0.0000 1.2679 -0.0810
vt10                 vt11                 0.0000 1.2848 -0.0822
vt9                  vt10                 0.0000 1.3126 -0.0838
vt8                  vt9                  0.0000 1.3382 -0.0845
vt7                  vt8                  0.0000 1.3625 -0.0833
vt6                  vt7                  0.0000 1.3866 -0.0800
vt5                  vt6                  0.0000 1.4266 -0.0745
vt4                  vt5                  0.0000 1.4484 -0.0675
vt3                  vt4                  0.0000 1.4747 -0.0570
vt2                  vt3                  0.0000 1.4925 -0.0484
vt1                  vt2                  0.0000 1.4925 -0.0364
vc7                  vt1                  0.0000 1.5106 -0.0278
vc6                  vc7                  0.0000 1.5331 -0.0120
vc5                  vc6                  0.0000 1.5494 -0.0059
vc4                  vc5                  0.0000 1.5636 -0.0061
vc3                  vc4                  0.0000 1.5774 -0.0080
vc2                  vc3                  0.0000 1.5902 -0.0080
vc1                  vc2                  0.0000 1.6118 -0.0011
skullbase            vc1                  0.0000 1.6183  0.0259
l_eyeball_joint      skullbase            0.0280 1.6305  0.0533
r_eyeball_joint      skullbase           -0.0280 1.6305  0.0533
l_sternoclavicular   vt1                  0.0760 1.4474 -0.0307
l_acromioclavicular  l_sternoclavicular   0.0902 1.4155 -0.0378
l_shoulder           l_acromioclavicular  0.1973 1.4281 -0.0302
l_elbow              l_shoulder           0.2015 1.1262 -0.0597
l_wrist              l_elbow              0.2025 0.8568 -0.0498
l_thumb1             l_wrist              0.1965 0.8376 -0.0450
l_thumb2             l_thumb1             0.1996 0.8251  0.0015
l_thumb3             l_thumb2             0.1959 0.8104  0.0306
l_thumb_distal_tip   l_thumb3             0.1964 0.8004  0.0643  site
l_index0             l_wrist              0.2027 0.7929 -0.0195
l_index1             l_index0             0.2027 0.7720 -0.0195
l_index2             l_index1             0.2020 0.7267 -0.0162
l_index3             l_index2             0.2011 0.7043 -0.0150
l_index_distal_tip   l_index3             0.2046 0.6757 -0.0157  site
l_middle0            l_wrist              0.2038 0.7934 -0.0445
l_middle1            l_middle0            0.2038 0.7723 -0.0445
l_middle2            l_middle1            0.2016 0.7178 -0.0418
l_middle3            l_middle2            0.2005 0.6916 -0.0409
l_middle_distal_tip  l_middle3            0.2035 0.6632 -0.0404  site
l_ring0              l_wrist              0.2017 0.7923 -0.0709
l_ring1              l_ring0              0.2017 0.7719 -0.0709
l_ring2              l_ring1              0.1986 0.7192 -0.0693
l_ring3              l_ring2              0.1974 0.6951 -0.0683
l_ring_distal_tip    l_ring3              0.2000 0.6652 -0.0670  site
l_pinky0             l_wrist              0.1992 0.7970 -0.0952
l_pinky1             l_pinky0             0.1992 0.7770 -0.0952
l_pinky2             l_pinky1             0.1968 0.7357 -0.0940
l_pinky3             l_pinky2             0.1958 0.7182 -0.0933
l_pinky_distal_tip   l_pinky3             0.1984 0.6914 -0.0928  site
r_sternoclavicular   vt1                 -0.0760 1.4474 -0.0307
r_acromioclavicular  r_sternoclavicular  -0.0902 1.4155 -0.0378
r_shoulder           r_acromioclavicular -0.1973 1.4281 -0.0302
r_elbow              r_shoulder          -0.2015 1.1262 -0.0597
r_wrist              r_elbow             -0.2025 0.8568 -0.0498
r_thumb1             r_wrist             -0.1965 0.8376 -0.0450
r_thumb2             r_thumb1            -0.1996 0.8251  0.0015
r_thumb3             r_thumb2            -0.1959 0.8104  0.0306
r_thumb_distal_tip   r_thumb3            -0.1964 0.8004  0.0643  site
r_index0             r_wrist             -0.2027 0.7929 -0.0195
r_index1             r_index0            -0.2027 0.7720 -0.0195
r_index2             r_index1            -0.2020 0.7267 -0.0162
r_index3             r_index2            -0.2011 0.7043 -0.0150
r_index_distal_tip   r_index3            -0.2046 0.6757 -0.0157  site
r_middle0            r_wrist             -0.2038 0.7934 -0.0445
r_middle1            r_middle0           -0.2038 0.7723 -0.0445
r_middle2            r_middle1           -0.2016 0.7178 -0.0418
r_middle3            r_middle2           -0.2005 0.6916 -0.0409
r_middle_distal_tip  r_middle3           -0.2035 0.6632 -0.0404  site
r_ring0              r_wrist             -0.2017 0.7923 -0.0709
r_ring1              r_ring0             -0.2017 0.7719 -0.0709
r_ring2              r_ring1             -0.1986 0.7192 -0.0693
r_ring3              r_ring2             -0.1974 0.6951 -0.0683
r_ring_distal_tip    r_ring3             -0.2000 0.6652 -0.0670  site
r_pinky0             r_wrist             -0.1992 0.7970 -0.0952
r_pinky1             r_pinky0            -0.1992 0.7770 -0.0952
r_pinky2             r_pinky1            -0.1968 0.7357 -0.0940
r_pinky3             r_pinky2            -0.1958 0.7182 -0.0933
r_pinky_distal_tip   r_pinky3            -0.1984 0.6914 -0.0928  site
l_hip                sacroiliac           0.0950 0.9171  0.0029
l_knee               l_hip                0.0867 0.4913  0.0318
l_ankle              l_knee               0.0801 0.0712 -0.0766
l_subtalar           l_ankle              0.0801 0.0000 -0.0368
l_midtarsal          l_subtalar           0.0801 0.0000  0.0368
l_metatarsal         l_midtarsal          0.0801 0.0039  0.0732
r_hip                sacroiliac          -0.0950 0.9171  0.0029
r_knee               r_hip               -0.0867 0.4913  0.0318
r_ankle              r_knee              -0.0801 0.0712 -0.0766
r_subtalar           r_ankle             -0.0801 0.0000 -0.0368
r_midtarsal          r_subtalar          -0.0801 0.0000  0.0368
r_metatarsal         r_midtarsal         -0.0801 0.0039  0.0732
"""


@dataclass(frozen=True)
class JointDef:
    name: str
    parent: str | None
    center: tuple[float, float, float]
    site: bool


def skeleton() -> list[JointDef]:
    """The default joints and sites, parents before children."""
    out = []
    for line in HANIM_DEFAULT_CENTRES.strip().splitlines():
        name, parent, x, y, z, *kind = line.split()
        centre = (float(x), float(y), float(z))
        out.append(JointDef(name, None if parent == "-" else parent, centre, kind == ["site"]))
    return out


CENTRES = {j.name: np.array(j.center) for j in skeleton()}


# --- surfaces --------------------------------------------------------------------------------
# Every surface is a stack of rings around an axis t. A ring is a superellipse with radii
# (ru, rv) along the frame (u, v = t x u); a ring of radius 0 is a single pole vertex. With
# that frame, triangles (a, b, c) taken in ring order wind counter-clockwise seen from outside.


@dataclass
class Mesh:
    positions: np.ndarray  # (V, 3) float64
    triangles: np.ndarray  # (T, 3) int64

    def mirrored(self) -> Mesh:
        """The mirror image through the body's median plane (x -> -x), still outward."""
        return Mesh(self.positions * [-1.0, 1.0, 1.0], self.triangles[:, ::-1].copy())


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def frame(t: np.ndarray, u_ref: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Right-handed (t, u, v): u is `u_ref` made perpendicular to t, v = t x u."""
    t = _unit(np.asarray(t, float))
    u = _unit(u_ref - np.dot(u_ref, t) * t)
    return t, u, np.cross(t, u)


def rings_mesh(centres, ru, rv, axes, m: int, power: float = 2.0) -> Mesh:
    """A closed surface through rings (R >= 3); the first and last must have radius 0."""
    t, u, v = axes
    theta = np.linspace(0.0, 2 * math.pi, m, endpoint=False)
    c, s = np.cos(theta), np.sin(theta)
    e = 2.0 / power  # superellipse: |cos|^e, |sin|^e keep the sign
    cu, sv = np.sign(c) * np.abs(c) ** e, np.sign(s) * np.abs(s) ** e
    centres = np.asarray(centres, float)
    body = slice(1, len(centres) - 1)
    ring = (centres[body, None, :] + np.asarray(ru)[body, None, None] * cu[None, :, None] * u
            + np.asarray(rv)[body, None, None] * sv[None, :, None] * v)
    positions = np.concatenate([centres[:1], ring.reshape(-1, 3), centres[-1:]])
    n_rings = len(centres) - 2
    k = np.arange(m)
    k1 = (k + 1) % m
    tris = [np.stack([np.zeros(m, int), 1 + k1, 1 + k], axis=1)]  # start pole
    for i in range(n_rings - 1):
        a, b = 1 + i * m + k, 1 + i * m + k1
        c2, d = b + m, a + m
        tris += [np.stack([a, b, c2], axis=1), np.stack([a, c2, d], axis=1)]
    last = 1 + (n_rings - 1) * m
    end = len(positions) - 1
    tris.append(np.stack([np.full(m, end), last + k, last + k1], axis=1))
    return Mesh(positions, np.concatenate(tris).astype(np.int64))


def smooth(xs, ys, x: np.ndarray) -> np.ndarray:
    """Cubic Hermite curve through the keys (xs, ys), finite-difference tangents; ys (K, d)."""
    xs, ys = np.asarray(xs, float), np.asarray(ys, float)
    slope = np.gradient(ys, xs, axis=0)
    i = np.clip(np.searchsorted(xs, x) - 1, 0, len(xs) - 2)
    h = xs[i + 1] - xs[i]
    s = np.clip((x - xs[i]) / h, 0.0, 1.0)
    if ys.ndim == 2:
        s, h = s[:, None], h[:, None]
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * ys[i] + (s3 - 2 * s2 + s) * h * slope[i]
            + (-2 * s3 + 3 * s2) * ys[i + 1] + (s3 - s2) * h * slope[i + 1])


def _dome(n: int, flat: float) -> tuple[np.ndarray, np.ndarray]:
    """Offsets (0 .. `flat`, outward) and radius factors (1 .. 0) of a cap's rings, pole last."""
    phi = np.linspace(0.0, math.pi / 2, n + 1)[1:]
    return np.sin(phi) * flat, np.cos(phi)


def limb(a, b, keys, m: int = 20, rows: int = 12, u_ref=(1.0, 0.0, 0.0), cap: int = 4,
         power: float = 2.0, caps: tuple[float, float] = (1.0, 1.0)) -> Mesh:
    """A tapered capsule along a -> b.

    `keys` are (s, ru, rv): s is the fraction of |ab| (it may run past 0 or 1), ru and rv the
    radii across and front-back. Each end gets a cap: `caps` scales its height (1 = round,
    small = flat, as at a sleeve's hem).
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    axes = frame(b - a, np.asarray(u_ref, float))
    length = float(np.linalg.norm(b - a))
    ks = np.asarray(keys, float)
    s = np.linspace(ks[0, 0], ks[-1, 0], rows)
    r = smooth(ks[:, 0], ks[:, 1:], s)
    d0, f0 = _dome(cap, caps[0] * float(r[0].mean()))
    d1, f1 = _dome(cap, caps[1] * float(r[-1].mean()))
    dist = np.concatenate([s[0] * length - d0[::-1], s * length, s[-1] * length + d1])
    ru = np.concatenate([r[0, 0] * f0[::-1], r[:, 0], r[-1, 0] * f1])
    rv = np.concatenate([r[0, 1] * f0[::-1], r[:, 1], r[-1, 1] * f1])
    return rings_mesh(a + dist[:, None] * axes[0], ru, rv, axes, m, power)


def loft(axis, u_ref, keys, lo: float, hi: float, m: int = 28, step: float = 0.012,
         power: float = 2.0, overlap: float = 0.0, cap: int = 3,
         caps: tuple[float, float] = (0.35, 0.35)) -> Mesh:
    """The part lo..hi of a body of revolution-like loft along `axis` (a unit body axis).

    `keys` rows are (s, cu, cv, ru, rv): position along the axis, the centre's offset along
    u and v, and the radii. `overlap` extends the part past lo and hi, shrinking it slightly
    there, so that neighbouring parts hide the seam when a joint turns.
    """
    axes = frame(np.asarray(axis, float), np.asarray(u_ref, float))
    t, u, v = axes
    ks = np.asarray(keys, float)
    lo, hi = max(lo, ks[0, 0]), min(hi, ks[-1, 0])
    a, b = max(lo - overlap, ks[0, 0]), min(hi + overlap, ks[-1, 0])
    fine = step / 2  # the tuck-in needs a few rings to stay smooth
    parts = [_steps(a, lo, fine), _steps(lo, hi, step), _steps(hi, b, fine)]
    s = np.unique(np.concatenate(parts))  # rings at lo and hi exactly
    prof = smooth(ks[:, 0], ks[:, 1:], s)
    # Past lo and hi the part tucks inside its neighbour, by up to 1.5 %; the quadratic start
    # keeps its surface (and normals) smooth where the neighbour takes over.
    past = np.clip((lo - s) / overlap, 0, 1) + np.clip((s - hi) / overlap, 0, 1) if overlap else 0
    shrink = 1.0 - 0.015 * np.square(past)
    centre = s[:, None] * t + prof[:, 0:1] * u + prof[:, 1:2] * v
    ru, rv = prof[:, 2] * shrink, prof[:, 3] * shrink
    d0, f0 = _dome(cap, caps[0] * float(min(ru[0], rv[0])))
    d1, f1 = _dome(cap, caps[1] * float(min(ru[-1], rv[-1])))
    centres = np.concatenate([centre[0] - d0[::-1, None] * t, centre, centre[-1] + d1[:, None] * t])
    rus = np.concatenate([ru[0] * f0[::-1], ru, ru[-1] * f1])
    rvs = np.concatenate([rv[0] * f0[::-1], rv, rv[-1] * f1])
    return rings_mesh(centres, rus, rvs, axes, m, power)


def _steps(a: float, b: float, step: float) -> np.ndarray:
    """Evenly spaced points from a to b inclusive, at most `step` apart."""
    return np.linspace(a, b, max(2, int(math.ceil((b - a) / step)) + 1)) if b > a else np.array([a])


def ellipsoid(centre, radii, m: int = 20, rows: int = 12) -> Mesh:
    """An ellipsoid with axis-aligned radii (rx, ry, rz), poles on the y axis."""
    cx, cy, cz = centre
    rx, ry, rz = radii
    phi = np.linspace(-math.pi / 2, math.pi / 2, rows + 1)
    ys = cy + ry * np.sin(phi)
    cos = np.cos(phi)
    cos[[0, -1]] = 0.0
    centres = np.stack([np.full_like(ys, cx), ys, np.full_like(ys, cz)], axis=1)
    axes = frame(np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0]))  # u = +x, v = -z
    return rings_mesh(centres, rx * cos, rz * cos, axes, m)


def merge(meshes: list[Mesh]) -> Mesh:
    offsets = np.cumsum([0] + [len(m.positions) for m in meshes[:-1]])
    return Mesh(np.concatenate([m.positions for m in meshes]),
                np.concatenate([m.triangles + o for m, o in zip(meshes, offsets, strict=True)]))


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
    keys = [(y, x, z, a, b) for y, x, z, a, b in TORSO]
    out = []
    for seg, joint, lo, hi in TORSO_PIECES:
        overlap = 0.0 if seg == "pelvis" else 0.02
        caps = (0.6 if seg == "pelvis" else 0.3, 0.3)
        mesh = loft(Y, X, keys, lo, hi, m=26, step=0.025, power=2.3, overlap=overlap,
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
        radii = [0.0098, 0.0088, 0.0080, 0.0072]
        for k, seg in enumerate(PHALANGES):
            a, b = c(chain[k]), c(chain[k + 1])
            tip = k == 2
            r0, r1 = radii[k] * scale, radii[k + 1] * scale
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
        keys = [(z, x, y, a, b) for z, x, y, a, b in SHOE]
        overlap = 0.012
        mesh = loft(Z, X, keys, lo, hi, m=14, step=0.02, power=2.6, overlap=overlap, caps=ends)
        pieces.append(Piece(f"l_{seg}", f"l_{joint}", [("shoes", mesh)]))
    return pieces


def mirror(piece: Piece) -> Piece:
    def swap(name: str) -> str:
        return "r_" + name[2:] if name.startswith("l_") else name

    shapes = [(mat, mesh.mirrored()) for mat, mesh in piece.shapes]
    return Piece(swap(piece.name), swap(piece.joint), shapes, tuple(map(swap, piece.sites)))


def figure() -> list[Piece]:
    """Every segment of the avatar."""
    left = left_eye() + left_arm() + left_leg()
    return torso_pieces() + head_pieces() + left + [mirror(p) for p in left]


# --- VRML 2.0 ----------------------------------------------------------------------------------

PROTOS = """\
PROTO Joint [
  exposedField SFVec3f    center           0 0 0
  exposedField MFNode     children         []
  exposedField MFFloat    llimit           []
  exposedField SFRotation limitOrientation 0 0 1 0
  exposedField SFString   name             ""
  exposedField SFRotation rotation         0 0 1 0
  exposedField SFVec3f    scale            1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFFloat    stiffness        [ 0 0 0 ]
  exposedField SFVec3f    translation      0 0 0
  exposedField MFFloat    ulimit           []
]
{
  Transform {
    center IS center
    children IS children
    rotation IS rotation
    scale IS scale
    scaleOrientation IS scaleOrientation
    translation IS translation
  }
}

PROTO Segment [
  field        SFVec3f  bboxCenter       0 0 0
  field        SFVec3f  bboxSize         -1 -1 -1
  exposedField SFVec3f  centerOfMass     0 0 0
  exposedField MFNode   children         []
  exposedField SFNode   coord            NULL
  exposedField MFNode   displacers       []
  exposedField SFFloat  mass             0
  exposedField MFFloat  momentsOfInertia [ 0 0 0 0 0 0 0 0 0 ]
  exposedField SFString name             ""
  eventIn      MFNode   addChildren
  eventIn      MFNode   removeChildren
]
{
  Group {
    addChildren IS addChildren
    bboxCenter IS bboxCenter
    bboxSize IS bboxSize
    children IS children
    removeChildren IS removeChildren
  }
}

PROTO Site [
  exposedField MFNode   children    []
  exposedField SFString name        ""
  exposedField SFVec3f  translation 0 0 0
  eventIn      MFNode   addChildren
  eventIn      MFNode   removeChildren
]
{
  Transform {
    addChildren IS addChildren
    children IS children
    removeChildren IS removeChildren
    translation IS translation
  }
}

PROTO Humanoid [
  field        SFVec3f    bboxCenter       0 0 0
  field        SFVec3f    bboxSize         -1 -1 -1
  exposedField SFVec3f    center           0 0 0
  exposedField MFNode     humanoidBody     []
  exposedField MFString   info             []
  exposedField MFNode     joints           []
  exposedField SFString   name             ""
  exposedField SFRotation rotation         0 0 1 0
  exposedField SFVec3f    scale            1 1 1
  exposedField SFRotation scaleOrientation 0 0 1 0
  exposedField MFNode     segments         []
  exposedField MFNode     sites            []
  exposedField SFVec3f    translation      0 0 0
  exposedField SFString   version          "1.1"
  exposedField MFNode     viewpoints       []
]
{
  Transform {
    bboxCenter IS bboxCenter
    bboxSize IS bboxSize
    center IS center
    rotation IS rotation
    scale IS scale
    scaleOrientation IS scaleOrientation
    translation IS translation
    children [
      Group { children IS viewpoints }
      Group { children IS humanoidBody }
    ]
  }
}
"""


def _num(v: float) -> str:
    text = f"{v:.4f}".rstrip("0").rstrip(".")  # 0.1 mm, the precision of the centre table
    return "0" if text in ("-0", "") else text


def _vec(v) -> str:
    return " ".join(_num(float(x)) for x in v)


def _material_node(name: str, used: set[str]) -> str:
    if name in used:
        return f"USE {name}"
    used.add(name)
    diffuse, specular, shininess = MATERIALS[name]
    return (f"DEF {name} Material {{ diffuseColor {_vec(diffuse)} specularColor "
            f"{_vec(specular)} shininess {_num(shininess)} ambientIntensity 0.3 }}")


def _rows(items: list[str], per_line: int) -> str:
    return ",\n".join(", ".join(items[i : i + per_line]) for i in range(0, len(items), per_line))


def _shape(material: str, mesh: Mesh, used: set[str], pad: str) -> list[str]:
    points = _rows([_vec(p) for p in mesh.positions], 4)
    index = _rows([f"{a} {b} {c} -1" for a, b, c in mesh.triangles.tolist()], 6)
    return [
        f"{pad}Shape {{",
        f"{pad}  appearance Appearance {{ material {_material_node(material, used)} }}",
        f"{pad}  geometry IndexedFaceSet {{",
        f"{pad}    creaseAngle 3.0",
        f"{pad}    coord Coordinate {{ point [",
        points,
        f"{pad}    ] }}",
        f"{pad}    coordIndex [",
        index,
        f"{pad}    ]",
        f"{pad}  }}",
        f"{pad}}}",
    ]


def vrml_text(pieces: list[Piece]) -> str:
    """The avatar as an H-Anim 1.1 VRML 2.0 file."""
    joints = [j for j in skeleton() if not j.site]
    sites = {j.name: j for j in skeleton() if j.site}
    children: dict[str | None, list[JointDef]] = {}
    for j in joints:
        children.setdefault(j.parent, []).append(j)
    by_joint: dict[str, list[Piece]] = {}
    for p in pieces:
        by_joint.setdefault(p.joint, []).append(p)
    used: set[str] = set()

    def joint_lines(j: JointDef, depth: int) -> list[str]:
        pad = "  " * depth
        out = [f"{pad}DEF hanim_{j.name} Joint {{", f'{pad}  name "{j.name}"',
               f"{pad}  center {_vec(j.center)}", f"{pad}  children ["]
        for p in by_joint.get(j.name, []):
            out += [f"{pad}    DEF hanim_{p.name} Segment {{", f'{pad}      name "{p.name}"',
                    f"{pad}      children ["]
            for material, mesh in p.shapes:
                out += _shape(material, mesh, used, pad + "        ")
            for s in p.sites:
                out += [f"{pad}        DEF hanim_{s} Site {{ name \"{s}\" translation "
                        f"{_vec(sites[s].center)} }}"]
            out += [f"{pad}      ]", f"{pad}    }}"]
        for child in children.get(j.name, []):
            out += joint_lines(child, depth + 2)
        return out + [f"{pad}  ]", f"{pad}}}"]

    def uses(names: list[str]) -> str:
        return ",\n".join(f"    USE hanim_{n}" for n in names)

    site_names = [s for p in pieces for s in p.sites]
    lines = [
        "#VRML V2.0 utf8",
        f"# {NAME}: an H-Anim 1.1 humanoid written by tools/make_avatar.py (do not edit).",
        "# Joint centres: the H-Anim default joint centres. Units: metres.",
        f"# {LICENCE}",
        "",
        PROTOS,
        f'WorldInfo {{ title "{NAME}" }}',
        "",
        "DEF Humanoid Humanoid {",
        f'  name "{NAME}"',
        '  version "1.1"',
        f'  info [ "authorName=snhc project" "copyright={LICENCE}" "humanoidVersion={NAME}" ]',
        "  humanoidBody [",
        *joint_lines(children[None][0], 2),
        "  ]",
        "  joints [",
        uses([j.name for j in joints]),
        "  ]",
        "  segments [",
        uses([p.name for p in pieces]),
        "  ]",
        "  sites [",
        uses(site_names),
        "  ]",
        '  viewpoints [ Viewpoint { position 0 1 3.2 description "front" } ]',
        "}",
    ]
    return "\n".join(lines) + "\n"


# --- the Body, built directly (the converter's output is the real pack) --------------------


def vertex_normals(positions: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit face normals, and vertex normals as the plain mean of the adjacent face normals."""
    p0, p1, p2 = (positions[triangles[:, k]] for k in range(3))
    fn = np.cross(p1 - p0, p2 - p0)
    fn /= np.maximum(np.linalg.norm(fn, axis=1, keepdims=True), 1e-30)
    vn = np.zeros_like(positions)
    for k in range(3):
        np.add.at(vn, triangles[:, k], fn)
    vn /= np.maximum(np.linalg.norm(vn, axis=1, keepdims=True), 1e-30)
    return fn, vn


def direct_body(pieces: list[Piece]) -> Body:
    """The avatar as a Body without going through VRML (for tests and previews)."""
    defs = [j for j in skeleton() if not j.site]
    index = {j.name: i for i, j in enumerate(defs)}
    joints = [Joint(j.name, index[j.parent] if j.parent else -1, np.array(j.center))
              for j in defs]
    names = list(MATERIALS)
    materials = [Material(n, diffuse=d, specular=s, shininess=sh, ambient_intensity=0.3)
                 for n, (d, s, sh) in MATERIALS.items()]
    segments = []
    for p in pieces:
        for k, (mat, mesh) in enumerate(p.shapes):
            fn, vn = vertex_normals(mesh.positions, mesh.triangles)
            name = p.name if k == 0 else f"{p.name}.{k + 1}"  # as content.hanim names them
            segments.append(Segment(name, index[p.joint], names.index(mat),
                                    mesh.positions.astype(np.float32), vn.astype(np.float32),
                                    mesh.triangles.astype(np.uint32), fn.astype(np.float32)))
    return Body(NAME, joints, segments, materials, 1.0,
                {"source": "tools/make_avatar.py", "licence": LICENCE})


# --- main ------------------------------------------------------------------------------------


def build(wrl_path: Path = WRL_PATH, pack_path: Path = PACK_PATH) -> Body:
    """Write the VRML file, convert it through the pipeline and save the pack."""
    from snhc.content.convert import convert
    from snhc.content.pack import save_pack

    wrl_path.parent.mkdir(parents=True, exist_ok=True)
    wrl_path.write_text(vrml_text(figure()), encoding="utf-8")
    conversion = convert(wrl_path)
    body = conversion.body
    body.provenance.setdefault("license", LICENCE)
    save_pack(body, pack_path)
    return body


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m snhc.tools.make_avatar", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--wrl", type=Path, default=WRL_PATH, help="VRML file to write")
    parser.add_argument("--pack", type=Path, default=PACK_PATH, help="pack folder to write")
    args = parser.parse_args(argv)
    body = build(args.wrl, args.pack)
    tris = sum(len(s.triangles) for s in body.segments)
    print(f"{args.wrl}: {len(body.joints)} joints, {len(body.segments)} segments, {tris} triangles")
    print(f"pack: {args.pack}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
