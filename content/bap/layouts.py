"""Named BAP numberings older than the final standard, and conversion to it.

* `n2068`: the N2068-era "169" layout (1998 draft; Greta C++ BAPTypes.h, oldBAP2newBAP.java):
  1-47 as today, 48-97 fingers, 98-169 spine c1..l5, 170-175 HumanoidRoot.
* `vreng-old`: VREng before June 2024 (bap.hpp at 350b78b1^): 1-47 as today, 48-119 spine,
  120-169 fingers, 170-175 HumanoidRoot. VREng's 2020 sweep files and sit.bap use it.

Both have 175 positions; the rows come from `legacy_layouts.csv` (see generate_tables.py).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

import numpy as np

_HERE = Path(str(files("snhc.content.bap")))  # packaged data


@dataclass(frozen=True, eq=False)
class Layout:
    """One legacy numbering: position (1-based) -> standard BAP number."""

    key: str
    source: str
    to_standard: dict[int, int]  # legacy position -> standard number
    names: dict[str, int]  # legacy spelling -> standard number

    @property
    def size(self) -> int:
        return max(self.to_standard)

    def convert(self, values: np.ndarray, masks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Renumber (F, 296) values and masks from this layout into the standard one.

        Positions past the layout's size have no meaning in it and are dropped (zero, unmasked);
        the caller decides whether to warn about them.
        """
        src = np.fromiter(self.to_standard, dtype=np.int64) - 1
        dst = np.fromiter(self.to_standard.values(), dtype=np.int64) - 1
        out_v = np.zeros_like(values)
        out_m = np.zeros_like(masks)
        out_v[..., dst] = values[..., src]
        out_m[..., dst] = masks[..., src]
        return out_v, out_m


def _load() -> dict[str, Layout]:
    with open(_HERE / "legacy_layouts.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    layouts = {}
    for key in dict.fromkeys(r["layout"] for r in rows):
        mine = [r for r in rows if r["layout"] == key]
        layouts[key] = Layout(
            key=key,
            source=mine[0]["source"],
            to_standard={int(r["index"]): int(r["standard_number"]) for r in mine},
            names={r["name"]: int(r["standard_number"]) for r in mine},
        )
    return layouts


LAYOUTS: dict[str, Layout] = _load()
