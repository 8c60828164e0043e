"""Many characters of one joint graph posed at once: local rotations in, skinning palettes out.

The same numbers as `ClipBinding.sample` / `pose_from_values` → `forward_kinematics` →
`skinning_matrices` (tested to 1e-9 on the real clips and bodies), laid out for numpy to stream
through them: components first, characters last. `rotations` (4, M, N) holds the local
quaternions of the M joints the `PosePlan` computes; `world` (12, M, N) the 3×4 affine rows of
their scene-frame transforms; every arithmetic step is one ufunc over (k, N) contiguous blocks,
with no Python loop over characters or joints, only over the plan's depth levels.

    batch = PoseBatch(graph, 1000, binding.turning)
    batch.sample([(binding, times, True)])          # or set_values(si) / set_pose(rows, pose)
    palettes = batch.solve()                        # (1000, J, 4, 4) float32, scene frame

Sampling slerps each character between its two frames as q = cos(αθ)·q0 + sin(αθ)·q⊥, where
q⊥ (the unit quaternion orthogonal to q0 in the plane of q0 and q1) and θ (their angle, in
[0, π/2] after taking the shorter arc) are worked out once per frame pair of the clip and kept,
not per character: that is `quat.slerp`'s formula, rearranged. sin(αθ) is a Taylor polynomial
(αθ in [0, π/2]: error below 7e-12), cos(αθ) = √(1 − sin²).

BAP values (`set_values`) turn each joint by the product of its BAPs' axis rotations: the
cos and sin of the half angles by Taylor polynomials where every turn is within ±π (every real
clip: twice as fast as numpy's float64 cos and sin here), numpy's otherwise; then per group
of joints of one width (1, 2, ... active BAPs) the products as one batched matmul.

A placement (body → scene) enters at the roots, W_root = P · T(t) · L_root, so it costs one
product per character, not one per joint; `body_world(i)` takes it off again for the one
character that asks (VMC, tests).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from math import factorial
from typing import TYPE_CHECKING

import numpy as np

from snhc.content.bap import BAPS, NUM_BAPS
from snhc.engine.cache import IdentityCache
from snhc.engine.pose.binding import _active_slots, pose_from_values
from snhc.engine.pose.graph import IDENTITY_SLOT, JointGraph
from snhc.engine.pose.quat import multiply as quat_multiply

if TYPE_CHECKING:
    from snhc.engine.pose.binding import ClipBinding, Pose

# sin x = x · (1 − x²/3! + x⁴/5! − ...) to x¹⁵: for |x| ≤ π/2 the error is below (π/2)¹⁷/17!
# (6e-12); cos x = 1 − x²/2! + x⁴/4! − ... to x¹⁶: below (π/2)¹⁸/18! (5e-13)
_SIN = tuple((-1) ** k / factorial(2 * k + 1) for k in range(8))
_COS = tuple((-1) ** k / factorial(2 * k) for k in range(9))
_HALF_TURN = np.pi / 2  # the largest half angle the polynomials take: a turn of ±π
# BAP k's rotation axis as (component 1..3 of the quaternion, sign); sign 0 pads (IDENTITY_SLOT)
_AXIS = np.ones(NUM_BAPS + 1, dtype=np.intp)
_SIGN = np.zeros(NUM_BAPS + 1)
for _b in BAPS:
    if _b.kind == "rotation":
        _AXIS[_b.number - 1] = 1 + int(np.argmax(np.abs(_b.axis)))
        _SIGN[_b.number - 1] = float(np.sum(_b.axis))

ClipGroup = tuple["ClipBinding", np.ndarray, bool]


@dataclass(frozen=True)
class _Group:
    """The joints of one width S (active BAPs) for `set_values`, and their buffers for n rows.

    A joint's rotation is f_0 · f_1 · ... with f_k = cos h_k + sin h_k · (±axis_k): a linear
    map (`table`, (k, 4, 2^S)) of the 2^S products of one cos or sin per slot (`terms`, two
    (k, 2^S, n) buffers; term b takes slot i's sin where bit S-1-i of b is set). `rows`: the
    joints' places in the plan; `where` (k, S): each slot's row of the cos/sin table."""

    rows: np.ndarray
    where: np.ndarray
    table: np.ndarray
    pair: np.ndarray
    terms: tuple[np.ndarray, np.ndarray]
    rotated: np.ndarray

    @classmethod
    def of(cls, rows: np.ndarray, slots: np.ndarray, where: np.ndarray, n: int) -> _Group:
        k, width = slots.shape
        basis = np.zeros((k, width, 2, 4))  # slot i's cos part (1) and sin part (±axis)
        basis[:, :, 0, 0] = 1.0
        joint, slot = np.indices(slots.shape)
        basis[joint, slot, 1, _AXIS[slots]] = _SIGN[slots]
        table = basis[:, 0]  # (k, 2, 4)
        for i in range(1, width):
            table = quat_multiply(table[:, :, None], basis[:, i][:, None]).reshape(k, -1, 4)
        return cls(rows=rows, where=where, table=np.ascontiguousarray(table.transpose(0, 2, 1)),
                   pair=np.empty((2, k, n)),
                   terms=(np.empty((k, 1 << width, n)), np.empty((k, 1 << width, n))),
                   rotated=np.empty((k, 4, n)))

    def turn(self, cos_sin: np.ndarray) -> np.ndarray:
        """The joints' rotations (k, 4, n) from the (2, U, n) cos and sin of the half angles."""
        where, pair, (terms, spare) = self.where, self.pair, self.terms
        k, width = where.shape
        np.take(cos_sin, where[:, 0], axis=1, out=pair, mode="clip")  # (2, k, n)
        terms[:, :2] = pair.transpose(1, 0, 2)
        for i in range(1, width):  # every product of one factor per slot: (k, 2^S, n)
            np.take(cos_sin, where[:, i], axis=1, out=pair, mode="clip")
            count = 1 << i
            np.multiply(terms[:, :count, None], pair.transpose(1, 0, 2)[:, None],
                        out=spare[:, : 2 * count].reshape(k, count, 2, -1))
            terms, spare = spare, terms
        return np.matmul(self.table, terms, out=self.rotated)  # (k, 4, n): Hamilton products


@dataclass(frozen=True)
class _Products:
    """`set_values`' tables for one set of active BAPs and n rows: `used`, the BAP columns
    read (their half angles, squares and cos/sin with one more row, the identity: angle 0),
    and the joints grouped by width (most joints of a real clip turn by one BAP)."""

    used: np.ndarray
    half: np.ndarray
    square: np.ndarray
    cos_sin: np.ndarray
    groups: tuple[_Group, ...]


class PoseBatch:
    """N characters of one graph: their local rotations and root translations, then `solve()`.

    rotations (4, M, N) and translation (3, N) are the inputs (filled by `sample`,
    `set_values` or `set_pose`, or written directly); placement (N, 4, 4) body → scene, or None
    for the identity. `solve()` fills `world` (12, M, N) and `palettes` (N, J, 4, 4) float32.
    """

    FEW = 8  # set_values for at most this many rows goes through pose_from_values
    # set_values' product table takes joints of at most this many active BAPs: 2^6 terms, as
    # the EPFL welcome.bap on Nancy (her spine folds up to 60 BAPs into one joint)
    WIDEST = 6
    PRODUCTS_KEPT = 8  # set_values' tables and buffers kept: per group of rows, per BAP set
    PAIR_TABLE = 1 << 21  # numbers (16 MB) of a clip's pair table kept per batch: 2,600 frames
    # of 89 joints, 6,600 of applause's 35

    def __init__(self, graph: JointGraph, count: int, turning: np.ndarray | None = None) -> None:
        if count < 1:
            raise ValueError(f"a pose batch needs at least one character, got {count}")
        self.graph = graph
        self.count = count
        self.plan = graph.plan(graph.turnable if turning is None else turning)
        m, n, joints = self.plan.size, count, len(graph.names)
        self.rotations = np.zeros((4, m, n))
        self.rotations[0] = 1.0
        self.translation = np.zeros((3, n))
        self.placement: np.ndarray | None = None
        self.world = np.empty((12, m, n))
        self.palettes = np.zeros((n, joints, 4, 4), dtype=np.float32)
        self._local = np.empty((12, m, n))
        self._scratch = np.empty((4, m, n))
        self._by_character = np.zeros((n, m, 16), dtype=np.float32)
        self._by_character[:, :, 15] = 1.0  # the bottom row 0 0 0 1
        self._pair = np.empty((9, m, n))  # each character's q0, q⊥, θ
        self._move = np.empty((6, n))  # and its two frames' root translations
        self._alpha = np.empty(n)
        self._pairs: IdentityCache[ClipBinding, tuple[np.ndarray, np.ndarray] | None] = (
            IdentityCache())
        self._products_for: dict[tuple[bytes, int], _Products] = {}  # one per mixed group
        self._spare = np.empty((4, m, n))
        read = graph.slots[self.plan.joints]
        self._columns = np.unique(read[read != IDENTITY_SLOT])  # the BAPs the plan's joints read
        self._parents: list[np.ndarray | None] = [None if isinstance(level.parents, slice) else
                         np.empty((12, len(level.parents), n)) for level in self.plan.levels]

    # -- inputs ---------------------------------------------------------------------------
    def set_pose(self, rows: slice, pose: Pose) -> None:
        """Rows `rows` from a `Pose` of as many rows, or of one row that holds for all."""
        rot = pose.rotations[:, self.plan.joints]  # (k, M, 4)
        self.rotations[:, :, rows] = rot.transpose(2, 1, 0)
        self.translation[:, rows] = pose.translation.T

    def set_values(self, si_values: np.ndarray, rows: slice = slice(None)) -> None:
        """Rows `rows` from (n, 296) BAP values in SI units, as `pose_from_values` reads them:
        each joint's rotation is the product of its BAPs' rotations, outermost first."""
        si = np.asarray(si_values, dtype=np.float64).reshape(-1, NUM_BAPS)
        graph, joints, n = self.graph, self.plan.joints, len(si)
        if n <= self.FEW:  # a live character or two: fewer numpy calls the reference way
            self.set_pose(rows, pose_from_values(graph, si))
            return
        active = np.zeros(NUM_BAPS, dtype=bool)  # a BAP zero in every row is the identity
        active[self._columns] = si[:, self._columns].any(axis=0)  # of those the plan reads
        products = self._products(active, n)
        if products is None:  # a joint with too many BAPs for the product table
            self.set_pose(rows, pose_from_values(graph, si))
            return
        half, cos_sin = products.half, products.cos_sin
        np.multiply(si[:, products.used].T, 0.5, out=half[:-1])  # the last row stays 0
        if -_HALF_TURN <= half.min() and half.max() <= _HALF_TURN:  # every real clip's turns
            _sin(half, cos_sin[1], products.square)  # twice as fast as np.cos and np.sin here
            _cos(products.square, cos_sin[0])
        else:
            np.cos(half, out=cos_sin[0])
            np.sin(half, out=cos_sin[1])
        q, spare = self.rotations[:, :, rows], self._spare[:, :, : n]
        for group in products.groups:
            q[:, group.rows] = group.turn(cos_sin).transpose(1, 0, 2)
        pre_post = graph.rest_factors
        if pre_post is not None:  # D_parent⁻¹ · R · D_j, as pose_from_values
            pre, post = (f[joints].T[:, :, None] for f in pre_post)
            _qmul(pre, q, spare, self._scratch[0, :, rows])
            _qmul(spare, post, q, self._scratch[0, :, rows])
        self.translation[:, rows] = (si[:, graph.translation_index] @ graph.translation_axes).T

    def _products(self, active: np.ndarray, n: int) -> _Products | None:
        """The tables and buffers `set_values` uses for n rows of the BAPs `active` (296,)
        bool, kept for each (BAP set, n) met, up to PRODUCTS_KEPT (several mixed groups of
        rows share a batch; the buffers are scratch, read out before `set_values` returns).
        None where a joint has more than WIDEST active BAPs (2^S terms would not pay)."""
        key = (active.tobytes(), n)
        if key in self._products_for:
            return self._products_for[key]
        slots = _active_slots(self.graph.slots[self.plan.joints], active)  # (M, S)
        if slots.shape[1] > self.WIDEST:
            return None
        used = np.unique(slots[slots != IDENTITY_SLOT])
        where = np.searchsorted(used, slots)  # IDENTITY_SLOT sorts past them all
        widths = np.maximum(1, np.sum(slots != IDENTITY_SLOT, axis=1))  # none: the identity
        groups = tuple(_Group.of(rows, slots[rows, :w], where[rows, :w], n)
                       for w in np.unique(widths) for rows in [np.flatnonzero(widths == w)])
        products = _Products(used=used, half=np.zeros((len(used) + 1, n)),
                             square=np.empty((len(used) + 1, n)),
                             cos_sin=np.empty((2, len(used) + 1, n)), groups=groups)
        if len(self._products_for) >= self.PRODUCTS_KEPT:  # the BAPs a mixer sets moved on
            self._products_for.clear()
        self._products_for[key] = products
        return products

    def sample(self, clips: Sequence[ClipGroup], start: int = 0) -> None:
        """Rows start, start+1, ...: each clip's characters in turn, at their clip times (the
        rules of `ClipBinding.sample`). One slerp for all of them, whatever clip they play."""
        row = start
        for binding, times, loop in clips:
            i0, i1, a = binding.frames_at(np.asarray(times, dtype=np.float64), loop)
            rows = slice(row, row + len(a))
            cached = self._pairs.get(binding, self._every_pair)
            if cached is not None:  # pair k is frames (k, k+1 mod F): the character's i0
                table, move, at = *cached, i0
            else:
                table, move, at = _pair_table(binding, self.plan.joints, i0, i1)
            np.take(table, at, axis=2, out=self._pair[:, :, rows], mode="clip")
            np.take(move, at, axis=1, out=self._move[:, rows], mode="clip")
            self._alpha[rows] = a
            row = rows.stop
        if row == start:
            return
        rows = slice(start, row)
        g, a, t = self._pair[:, :, rows], self._alpha[rows], self._move[:, rows]
        x = np.multiply(g[8], a, out=self._scratch[0, :, rows])  # αθ
        weights = self._scratch[1:3, :, rows]  # cos αθ, sin αθ
        cos, sin = weights
        _sin(x, sin, self._scratch[3, :, rows])
        np.multiply(sin, sin, out=cos)
        np.subtract(1.0, cos, out=cos)
        np.maximum(cos, 0.0, out=cos)  # the polynomial overshoots 1 by 6e-12 at π/2
        np.sqrt(cos, out=cos)
        m = self.plan.size  # q = cos·q0 + sin·q⊥, in one pass
        np.einsum("smn,scmn->cmn", weights, g[0:8].reshape(2, 4, m, -1),
                  out=self.rotations[:, :, rows])
        np.multiply(t[3:], a, out=self.translation[:, rows])
        np.multiply(t[:3], 1.0 - a, out=t[:3])
        self.translation[:, rows] += t[:3]

    def _every_pair(self, binding: ClipBinding) -> tuple[np.ndarray, np.ndarray] | None:
        """The pair table of every frame k and k+1 (mod F), for a clip short enough to keep it
        (`PAIR_TABLE` numbers at most); None for a longer clip (its pairs are worked out per
        sample then, from the binding's cached chunks)."""
        frames = binding.num_frames
        if 9 * self.plan.size * frames > self.PAIR_TABLE:
            return None
        k = np.arange(frames)
        table, move, _ = _pair_table(binding, self.plan.joints, k, (k + 1) % frames)
        return table, move

    # -- the work -------------------------------------------------------------------------
    def solve(self) -> np.ndarray:
        """Local transforms, forward kinematics level by level, palettes: (N, J, 4, 4)."""
        plan, local, world, n = self.plan, self._local, self.world, self.count
        _local_affines(self.rotations, plan.centers, local, self._scratch)
        roots = plan.roots
        local[3::4, :roots] += self.translation[:, None, :]  # W_root = T(t) · L_root
        if self.placement is None:
            world[:, :roots] = local[:, :roots]
        else:
            place = np.asarray(self.placement, dtype=np.float64)[:, :3, :]  # (N, 3, 4)
            _compose(place.transpose(1, 2, 0)[:, :, None, :], _rows(local, 0, roots),
                     _rows(world, 0, roots))
        for level, copy in zip(plan.levels, self._parents, strict=True):
            k = level.stop - level.start
            if isinstance(level.parents, slice) or copy is None:  # a chain: a view
                parents = world[:, level.parents]
            else:  # where it branches, gathered into a kept buffer
                parents = np.take(world, level.parents, axis=1, out=copy, mode="clip")
            _compose(parents.reshape(3, 4, k, n), _rows(local, level.start, level.stop),
                     _rows(world, level.start, level.stop))
        # characters first, in float32, for the computed joints only (16 rows at a time: each
        # row's 12 planes are pages apart), then every joint copies its row's 4x4 (64 bytes)
        for start in range(0, plan.size, 16):
            rows = slice(start, start + 16)
            self._by_character[:, rows, :12] = world[:, rows].transpose(2, 1, 0)
        np.take(self._by_character, plan.rows, axis=1, out=self.palettes.reshape(n, -1, 16),
                mode="clip")  # the rows are valid: "clip" skips the checks and a buffer
        return self.palettes

    def body_world(self, i: int) -> np.ndarray:
        """(J, 4, 4) float64 joint transforms of character i in its body frame (as
        `forward_kinematics` gives them), after `solve()`."""
        joints = len(self.plan.rows)
        out = np.zeros((joints, 4, 4))
        out[:, 3, 3] = 1.0
        out[:, :3, :] = self.world[:, self.plan.rows, i].reshape(3, 4, joints).transpose(2, 0, 1)
        if self.placement is not None:
            out = np.linalg.inv(np.asarray(self.placement[i], dtype=np.float64)) @ out
        return out


def _qmul(a: np.ndarray, b: np.ndarray, out: np.ndarray, tmp: np.ndarray) -> None:
    """out = a·b (Hamilton product) for quaternions stored components first; `out` must be
    neither a nor b. Without temporaries: `quat.multiply`'s formula, term by term."""
    terms = (((0, 0, 1), (1, 1, -1), (2, 2, -1), (3, 3, -1)),  # w = aw bw − ax bx − ay by − az bz
             ((0, 1, 1), (1, 0, 1), (2, 3, 1), (3, 2, -1)),  # x = aw bx + ax bw + ay bz − az by
             ((0, 2, 1), (1, 3, -1), (2, 0, 1), (3, 1, 1)),  # y = aw by − ax bz + ay bw + az bx
             ((0, 3, 1), (1, 2, 1), (2, 1, -1), (3, 0, 1)))  # z = aw bz + ax by − ay bx + az bw
    for c, row in enumerate(terms):
        (i, j, _), *rest = row
        np.multiply(a[i], b[j], out=out[c])
        for i, j, sign in rest:
            np.multiply(a[i], b[j], out=tmp)
            if sign > 0:
                out[c] += tmp
            else:
                out[c] -= tmp


def _rows(a: np.ndarray, start: int, stop: int) -> np.ndarray:
    """Rows start..stop of a (12, M, N) affine array as (3, 4, k, N): a view."""
    return a[:, start:stop].reshape(3, 4, stop - start, a.shape[2])


def _compose(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """out = a · b for 3×4 affines stored (3, 4, k, N) (row, column, joint, character); `a` may
    broadcast over k. Per row r: out[r] = a[r,0]·b[0] + a[r,1]·b[1] + a[r,2]·b[2] + a[r,3]·e₃.
    (One einsum pass: a quarter faster here than three products and two sums, same bits.)"""
    np.einsum("rkjn,kcjn->rcjn", a[:, :3], b, out=out)
    out[:, 3] += a[:, 3]


def _local_affines(q: np.ndarray, centers: np.ndarray, out: np.ndarray,
                   scratch: np.ndarray) -> None:
    """(4, M, N) unit quaternions -> (12, M, N) rows of [R | c − R·c] (rotation about c), with
    `quat.to_matrix`'s formula: R[0,0] = 1 − 2(y² + z²), R[0,1] = 2(xy − wz), ..."""
    w, x, y, z = q
    x2, y2, z2 = (np.add(v, v, out=scratch[k]) for k, v in enumerate((x, y, z)))
    t = scratch[3]
    xx, yy, zz = (np.multiply(v, v2, out=out[k]) for k, v, v2 in ((3, x, x2), (7, y, y2),
                                                                  (11, z, z2)))
    for entry, u, v in ((0, yy, zz), (5, xx, zz), (10, xx, yy)):  # the diagonal
        np.add(u, v, out=out[entry])
        np.subtract(1.0, out[entry], out=out[entry])
    for plus, minus, u, v2, s2 in ((4, 1, x, y2, z2), (2, 8, x, z2, y2), (9, 6, y, z2, x2)):
        # R[1,0] = 2xy + 2wz, R[0,1] = 2xy − 2wz; R[0,2] = 2xz + 2wy, R[2,0] = 2xz − 2wy; ...
        np.multiply(u, v2, out=out[minus])
        np.multiply(w, s2, out=t)
        np.add(out[minus], t, out=out[plus])
        out[minus] -= t
    rows = out.reshape(3, 4, *out.shape[1:])  # offset c − R·c, into column 3
    np.einsum("rkmn,km->rmn", rows[:, :3], centers[:, :, 0], out=rows[:, 3])
    np.subtract(centers, rows[:, 3], out=rows[:, 3])


def _sin(x: np.ndarray, out: np.ndarray, square: np.ndarray) -> np.ndarray:
    """sin x for |x| ≤ π/2 by its Taylor polynomial (Horner in x²), into `out`; x² is left in
    `square`."""
    np.multiply(x, x, out=square)
    np.multiply(square, _SIN[-1], out=out)
    for c in _SIN[-2:0:-1]:
        out += c
        out *= square
    out += _SIN[0]
    out *= x
    return out


def _cos(square: np.ndarray, out: np.ndarray) -> np.ndarray:
    """cos x for |x| ≤ π/2 from x² by its Taylor polynomial (Horner), into `out`."""
    np.multiply(square, _COS[-1], out=out)
    for c in _COS[-2:0:-1]:
        out += c
        out *= square
    out += _COS[0]
    return out


def _pair_table(binding: ClipBinding, joints: np.ndarray, i0: np.ndarray,
                i1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For the distinct frame pairs (i0, i1) of one clip: (9, M, U) q0, q⊥, θ per joint and
    (6, U) both root translations; and each character's pair."""
    frames = binding.num_frames
    pairs, inverse = np.unique(i0 * frames + i1, return_inverse=True)
    p0, p1 = pairs // frames, pairs % frames
    needed = np.unique(np.concatenate([p0, p1]))
    pose = binding.frames(needed)
    rot = pose.rotations[:, joints]  # (K, M, 4)
    k0, k1 = np.searchsorted(needed, p0), np.searchsorted(needed, p1)
    q0, q1 = rot[k0], rot[k1]
    q1 = np.where(np.sum(q0 * q1, axis=-1, keepdims=True) < 0.0, -q1, q1)  # the shorter arc
    theta = 2.0 * np.arctan2(np.linalg.norm(q1 - q0, axis=-1), np.linalg.norm(q1 + q0, axis=-1))
    sin_theta = np.sin(theta)[..., None]
    apart = sin_theta > 0.0  # the same rotation at both frames: q⊥ unused (sin 0 = 0)
    perp = np.where(apart, (q1 - q0 * np.cos(theta)[..., None]) / np.where(apart, sin_theta, 1.0),
                    0.0)
    table = np.concatenate([q0, perp, theta[..., None]], axis=-1)  # (U, M, 9)
    move = np.concatenate([pose.translation[k0], pose.translation[k1]], axis=-1)  # (U, 6)
    return np.ascontiguousarray(table.transpose(2, 1, 0)), np.ascontiguousarray(move.T), inverse
