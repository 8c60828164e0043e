"""The joint graph of one body: parents, rest centres, depth levels and the BAP drive table.

Each joint's local rotation is an ordered product of BAP rotations about the joint centre. The
drive table is a padded (J, S) array of BAP indices (`slots`), so turning BAP values into local
rotations is a gather and a pairwise product, with no Python loop over joints (see `binding`).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from snhc.content.bap import BAPS, NUM_BAPS
from snhc.content.errors import SnhcError
from snhc.content.model import Body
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
    """

    def __init__(
        self,
        names: list[str],
        parents: np.ndarray,
        centers: np.ndarray,
        *,
        order: str = DEFAULT_ORDER,
        metres_per_unit: float = 1.0,
        name: str = "",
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

    @classmethod
    def from_body(cls, body: Body, order: str = DEFAULT_ORDER) -> JointGraph:
        return cls(
            [j.name for j in body.joints],
            body.parents,
            body.centers,
            order=order,
            metres_per_unit=body.metres_per_unit,
            name=body.name,
        )

    def index(self, joint: str) -> int:
        """Index of a joint by name (KeyError if the body has none)."""
        return self._index[joint]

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
