"""The joint graph of one body: parents, rest centres, depth levels and the BAP drive table.

Each joint's local rotation is an ordered product of BAP rotations about the joint centre. The
drive table is a padded (J, S) array of BAP indices (`slots`), so turning BAP values into local
rotations is a gather and a pairwise product, with no Python loop over joints (see `binding`).

A body whose rest pose is not H-Anim's default (a T-pose avatar) gives each joint a constant
`rest` rotation D_j, taking its bone from the body's own rest onto the default pose; the local
rotation is then D_parent⁻¹ · R_bap · D_j (docs/pose.md, "Rest offsets").
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from snhc.content.bap import BAPS, NUM_BAPS
from snhc.content.errors import SnhcError
from snhc.content.model import Body
from snhc.engine.pose import quat
from snhc.engine.pose.plan import PosePlan
from snhc.engine.pose.skeleton import CHAIN_OF, ROOT, fold_target, standard_depth

ORDERS = ("xyz", "xzy", "yxz", "yzx", "zxy", "zyx")
# R = Rz·Rx·Ry: twisting/torsion (about the bone's own long axis, +Y in the rest pose) first,
# then flexion/tilt, then abduction/roll. Greta's "zyx" swings a flexed forearm sideways by
# its twisting BAP; see docs/pose.md ("Rotation order").
DEFAULT_ORDER = "zxy"
IDENTITY_SLOT = NUM_BAPS  # index of the identity quaternion appended after the 296 BAPs

ROTATION_BAPS = tuple(b.number for b in BAPS if b.kind == "rotation")
TRANSLATION_BAPS = tuple(b.number for b in BAPS if b.kind == "translation")  # 181, 182, 183


def _joint(number: int) -> str:
    """The H-Anim joint a rotation BAP turns (every rotation BAP has one)."""
    joint = BAPS[number - 1].joint
    if joint is None:
        raise ValueError(f"BAP {number} turns no joint")
    return joint


def _channel(number: int) -> str:
    """The rotation channel of a BAP: the body axis its signed axis lies on."""
    return "xyz"[int(np.argmax(np.abs(BAPS[number - 1].axis)))]


def _levels(parents: np.ndarray) -> tuple[np.ndarray, ...]:
    """Joint indices grouped by depth (roots first); rejects cycles and bad parent indices."""
    count = len(parents)
    depth = np.full(count, -1)
    for start in range(count):
        path, j = [], start
        while j >= 0:
            if j >= count or j in path:
                raise SnhcError(f"joint hierarchy is not a tree at joint index {j}")
            if depth[j] >= 0:
                break
            path.append(j)
            j = int(parents[j])
        base = -1 if j < 0 else depth[j]
        for k, joint in enumerate(reversed(path)):
            depth[joint] = base + 1 + k
    return tuple(np.flatnonzero(depth == d) for d in range(int(depth.max(initial=-1)) + 1))


def _ranges(numbers: Iterable[int]) -> str:
    """[24, 26, 27, 28] -> '24, 26-28'."""
    runs: list[list[int]] = []
    for n in sorted(numbers):
        if runs and n == runs[-1][-1] + 1:
            runs[-1].append(n)
        else:
            runs.append([n])
    return ", ".join(f"{r[0]}-{r[-1]}" if len(r) > 1 else str(r[0]) for r in runs)


class JointGraph:
    """Joints of one body (model order and units) and which BAPs drive which joint.

    names, parents (J,) int32, centers (J, 3) float64: the body's joints.
    levels: joint indices by depth, roots first (forward kinematics walks them).
    slots (J, S) int: BAP indices (0-based) composed left to right into each joint's local
        rotation; IDENTITY_SLOT pads.
    drives {bap number: joint name}: every rotation BAP that moves a joint, folded ones included.
    folded {bap number: joint name}: BAPs whose own joint the body lacks, moved onto another.
    dropped [bap number]: standard rotation BAPs with no joint to act on.
    rest (J, 4) or None: each joint's rest offset D_j (a unit quaternion), None for a body at
        H-Anim's default pose; `rest_factors` gives (D_parent⁻¹, D_j) per joint.
    """

    PLANS = 8  # pose plans kept per graph (one per set of turning joints in use)

    def __init__(
        self,
        names: list[str],
        parents: np.ndarray,
        centers: np.ndarray,
        *,
        order: str = DEFAULT_ORDER,
        metres_per_unit: float = 1.0,
        name: str = "",
        rest: np.ndarray | None = None,
    ) -> None:
        if order not in ORDERS:
            raise SnhcError(f"rotation order {order!r} is not one of {', '.join(ORDERS)}")
        if not names:
            raise SnhcError(f"body {name!r} has no joints to animate")
        self.name = name
        self.names = tuple(names)
        self.parents = np.asarray(parents, dtype=np.int32)
        self.centers = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
        if not len(self.parents) == len(self.centers) == len(self.names):
            raise SnhcError(f"body {name!r}: {len(self.names)} joints but {len(self.parents)} "
                            f"parents and {len(self.centers)} centres")
        self.order = order
        self.metres_per_unit = float(metres_per_unit)
        self.levels = _levels(self.parents)
        self.roots = self.levels[0]
        self._index = {n: i for i, n in reversed(list(enumerate(self.names)))}
        self._bind_baps()
        self.rest = self._check_rest(rest)
        self._plans: dict[bytes, PosePlan] = {}

    @classmethod
    def from_body(cls, body: Body, order: str = DEFAULT_ORDER,
                  rest: np.ndarray | None = None) -> JointGraph:
        return cls(
            [j.name for j in body.joints],
            body.parents,
            body.centers,
            order=order,
            metres_per_unit=body.metres_per_unit,
            name=body.name,
            rest=rest,
        )

    def index(self, joint: str) -> int:
        """Index of a joint by name (KeyError if the body has none)."""
        return self._index[joint]

    # -- rest offsets and pose plans ------------------------------------------------------------
    def _check_rest(self, rest: np.ndarray | None) -> np.ndarray | None:
        if rest is None:
            return None
        rest = np.asarray(rest, dtype=np.float64)
        if rest.shape != (len(self.names), 4):
            raise SnhcError(f"body {self.name!r}: rest offsets have shape {rest.shape}, "
                            f"expected ({len(self.names)}, 4) quaternions")
        norm = np.linalg.norm(rest, axis=1, keepdims=True)
        if not np.all(np.abs(norm - 1.0) < 1e-6):
            raise SnhcError(f"body {self.name!r}: rest offsets must be unit quaternions")
        return rest / norm

    @property
    def rest_factors(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(pre, post) (J, 4): local rotation = pre · R_bap · post, pre = D_parent⁻¹, post = D_j;
        None without rest offsets."""
        if self.rest is None:
            return None
        parent = np.where(self.parents >= 0, self.parents, 0)
        pre = np.where((self.parents >= 0)[:, None], quat.conjugate(self.rest[parent]),
                       quat.IDENTITY)
        return pre, self.rest

    @property
    def turnable(self) -> np.ndarray:
        """(J,) bool: joints some BAP can turn, or with a rest offset (the rest never turn)."""
        return self.turning(np.ones(NUM_BAPS, dtype=bool))

    def turning(self, active: np.ndarray) -> np.ndarray:
        """(J,) bool: joints whose local rotation can leave the identity when only the BAPs in
        `active` (296,) bool are non-zero."""
        live: np.ndarray = np.append(np.asarray(active, dtype=bool), False)[self.slots]
        turning = np.any(live, axis=1)
        factors = self.rest_factors
        if factors is not None:
            still = np.all(factors[0] == quat.IDENTITY, axis=1) & np.all(
                factors[1] == quat.IDENTITY, axis=1)
            turning |= ~still
        return np.asarray(turning)

    def plan(self, turning: np.ndarray) -> PosePlan:
        """The pose plan for these turning joints (J,) bool, built once and kept (a few)."""
        key = np.asarray(turning, dtype=bool).tobytes()
        plan = self._plans.get(key)
        if plan is None:
            if len(self._plans) >= self.PLANS:
                self._plans.pop(next(iter(self._plans)))
            plan = self._plans[key] = PosePlan(self, turning)
        return plan

    # -- the BAP -> joint table ---------------------------------------------------------------
    def _target(self, joint: str, present: frozenset[str]) -> str | None:
        target = fold_target(joint, present)
        if target is None and joint == ROOT:  # a body rooted elsewhere: its first root moves
            target = self.names[int(self.roots[0])]
        return target

    def _bind_baps(self) -> None:
        self.drives: dict[int, str] = {}
        self.folded: dict[int, str] = {}
        self.dropped: list[int] = []
        entries: dict[int, list[tuple[int, int, int]]] = {}
        present = frozenset(self._index)
        for number in ROTATION_BAPS:
            source = _joint(number)
            target = self._target(source, present)
            if target is None:
                self.dropped.append(number)
                continue
            self.drives[number] = target
            if target != source:
                self.folded[number] = target
            # Compose along the chain from the trunk outwards, and within one standard joint
            # by the rotation order, so the world orientation of everything below the target
            # is what the full skeleton would give.
            key = (standard_depth(source), self.order.index(_channel(number)), number - 1)
            entries.setdefault(self._index[target], []).append(key)
        width = max((len(e) for e in entries.values()), default=1)
        self.slots = np.full((len(self.names), width), IDENTITY_SLOT, dtype=np.intp)
        for joint, keys in entries.items():
            self.slots[joint, : len(keys)] = [k[2] for k in sorted(keys)]
        # metres along the body axes -> model units: rows are the axes of BAPs 181-183
        axes = np.array([BAPS[n - 1].axis for n in TRANSLATION_BAPS])
        self.translation_axes = axes / self.metres_per_unit
        self.translation_index = np.array(TRANSLATION_BAPS) - 1

    # -- the player's report ------------------------------------------------------------------
    def report(self, used: Iterable[int] | None = None) -> str:
        """What drives what: driven joints, folded and dropped BAPs (only `used` ones if given)."""
        keep = set(range(1, NUM_BAPS + 1)) if used is None else set(used)
        order = "·".join(f"R{c}" for c in self.order)
        by_joint: dict[str, list[int]] = {}
        for number, joint in self.drives.items():
            if number in keep:
                by_joint.setdefault(joint, []).append(number)
        driven = [n for n in self.names if n in by_joint]
        lines = [
            f"{self.name or 'body'}: {len(self.names)} joints, {len(driven)} driven by BAPs, "
            f"rotation order R = {order}"
        ]
        for joint in driven:
            lines.append(f"  {joint} <- BAP {_ranges(by_joint[joint])}")
        into: dict[str, list[int]] = {}
        for number, joint in self.folded.items():
            if number in keep:
                into.setdefault(joint, []).append(number)
        for joint in (n for n in self.names if n in into):
            sources = dict.fromkeys(_joint(n) for n in sorted(into[joint]))
            numbers = _ranges(into[joint])
            lines.append(f"  folded into {joint}: {', '.join(sources)} (BAP {numbers})")
        dropped = [n for n in self.dropped if n in keep]
        if dropped:
            chains = dict.fromkeys(CHAIN_OF[_joint(n)][0] for n in dropped)
            lines.append(f"  dropped {len(dropped)} BAPs ({_ranges(dropped)}): no joint on chain "
                         + ", ".join(chains))
        return "\n".join(lines)
