"""The 296 MPEG-4 Body Animation Parameters (186 standard + 110 extension) as facts.

The rows live in `bap_table.csv` next to this module (generated once from the project's research
tables by `generate_tables.py`). Conventions (docs/bap-files.md):

* rotation BAPs: file value x 1e-5 = radians, about `axis`, a signed unit vector in the H-Anim
  body frame (+X the humanoid's left, +Y up, +Z forward) taken from Visage `BAPRotationAxis[]`
  (except rt_body_tilt, -X on the EPFL data: `generate_tables.AXIS_OVERRIDES`); the same axis
  serves left and right joints (no mirroring).
* translation BAPs 181-183 (HumanoidRoot): file value = millimetres along `axis`.
* extension BAPs 187-296: content-defined; no joint, no axis, passed through unscaled.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

import numpy as np

NUM_BAPS = 296
NUM_STANDARD = 186

_HERE = Path(str(files("snhc.content.bap")))  # packaged data
_AXES = {"X": 0, "Y": 1, "Z": 2}
_UNIT_SI = {"1e-5 rad": 1e-5, "mm": 1e-3, "application": 1.0}


@dataclass(frozen=True, eq=False)
class BapDef:
    """One BAP: its number (1-based), names, the H-Anim joint it drives and how."""

    number: int
    name: str
    alt_names: tuple[str, ...]  # spellings real files and tools use (EPFL, VREng, GPAC, ...)
    joint: str | None  # H-Anim joint; None for extension BAPs
    kind: str  # "rotation" | "translation" | "extension" (187-296)
    dof: str  # flexion, abduct, twisting, tilt, torsion, roll, pivot, rotate, turn, ...
    axis: np.ndarray  # (3,) signed unit vector in the body frame; zeros for extension BAPs
    group: int  # bitstream mask group 1..24
    group_name: str
    bqp: int  # standard quantiser step
    unit: str  # "1e-5 rad" | "mm" | "application"
    description: str
    notes: str  # caveats where the sources disagree (wrist axes, rt_body_tilt sign, ...)

    @property
    def unit_si(self) -> float:
        """File value x unit_si = radians (rotations) or metres (translations)."""
        return _UNIT_SI[self.unit]


def _axis(code: str) -> np.ndarray:
    axis = np.zeros(3)
    if code:
        axis[_AXES[code[1]]] = -1.0 if code[0] == "-" else 1.0
    axis.flags.writeable = False
    return axis


def _load() -> tuple[BapDef, ...]:
    with open(_HERE / "bap_table.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return tuple(
        BapDef(
            number=int(r["number"]),
            name=r["name"],
            alt_names=tuple(n for n in r["alt_names"].split("|") if n),
            joint=r["joint"] or None,
            kind=r["kind"],
            dof=r["dof"],
            axis=_axis(r["axis"]),
            group=int(r["group"]),
            group_name=r["group_name"],
            bqp=int(r["bqp"]),
            unit=r["unit"],
            description=r["description"],
            notes=r["notes"],
        )
        for r in rows
    )


BAPS: tuple[BapDef, ...] = _load()
assert [b.number for b in BAPS] == list(range(1, NUM_BAPS + 1)), "bap_table.csv is out of order"

UNIT_SI: np.ndarray = np.array([b.unit_si for b in BAPS])
UNIT_SI.flags.writeable = False


def _key(name: str) -> str:
    return name.strip().lower().replace("-", "_")


def _build_index() -> dict[str, int]:
    """Lower-cased spelling -> BAP number. Standard names win; an alternative spelling that
    would name two different BAPs is left out rather than guessed."""
    from snhc.content.bap.layouts import LAYOUTS  # legacy names are spellings too

    index = {_key(b.name): b.number for b in BAPS}
    candidates: dict[str, set[int]] = {}
    for b in BAPS:
        for alt in b.alt_names:
            candidates.setdefault(_key(alt), set()).add(b.number)
    for layout in LAYOUTS.values():
        for name, number in layout.names.items():
            candidates.setdefault(_key(name), set()).add(number)
    for key, numbers in candidates.items():
        if key not in index and len(numbers) == 1:
            index[key] = numbers.pop()
    return index


_INDEX: dict[str, int] | None = None


def by_name(name: str) -> BapDef:
    """The BAP for a standard name or an alternative spelling (case-insensitive, '-' = '_').

    `by_name("r_shoulder_abduct")`, `by_name("pelvic_tilt")`, `by_name("C1_ROLL")`,
    `by_name("vc1roll")` and `by_name("l_shoulder_twist")` (VREng file names) all work.
    Raises KeyError for an unknown name.
    """
    global _INDEX
    if _INDEX is None:
        _INDEX = _build_index()
    key = _key(name)
    number = _INDEX.get(key) or _INDEX.get(key + "ing")  # VREng's "*_twist" = "*_twisting"
    if number is None:
        raise KeyError(f"unknown BAP name: {name!r}")
    return BAPS[number - 1]
