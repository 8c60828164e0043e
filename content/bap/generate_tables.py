"""One-off generator: ../shared/data/spec/*.csv -> the committed tables in this package.

Run from the repository root: `.venv/bin/python -m content.bap.generate_tables`. The package
never reads ../shared at run time; it reads the two CSV files this script writes next to it:

* `bap_table.csv`: one row per BAP (1..296) with the facts the player needs, the signed
  rotation axis taken from the Visage `BAPRotationAxis[]` column (but see AXIS_OVERRIDES), and
  the sources and caveats.
* `legacy_layouts.csv`: the N2068-era (169/175) and VREng pre-2024 numberings, index -> standard.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
SPEC = HERE.parents[2] / "shared" / "data" / "spec"

TABLE_COLUMNS = ["number", "name", "alt_names", "joint", "kind", "dof", "axis", "group",
                 "group_name", "bqp", "unit", "description", "notes", "sources"]
# Visage axis codes 4/5/6 are translations along X/Y/Z; the signed rotation axes are written
# as "+X", "-Y", ... already. Extension BAPs have no axis.
TRANSLATION_AXIS = {"4": "+X", "5": "+Y", "6": "+Z"}
UNITS = {"1e-5 rad": "1e-5 rad", "mm (see notes)": "mm", "application-defined": "application"}
LAYOUT_KEYS = {"N2068": "n2068", "VREng pre-2024-06": "vreng-old"}
# Where real data overrules the Visage axis (docs/bap-files.md, "Two questioned signs"):
# EPFL curious.bap sets rt_body_tilt = -sacroiliac_tilt in every frame (frame 79: -53911 and
# +53911), which keeps the legs planted under a 30.9 degree forward lean only if both turn
# about the same axis, -X; with Visage's +X the unanimated right foot rises 0.35 m.
AXIS_OVERRIDES = {
    "186": ("-X", "axis -X, not Visage's +X: EPFL curious.bap (philippedax/vreng@93ec3365 "
                  "data/bap/curious.bap) sets it to minus sacroiliac_tilt in every frame, a "
                  "forward lean with the legs planted only if both turn about -X"),
}


def _alt_names(field: str) -> str:
    """`'GPAC:vc1roll; VREng:C1_ROLL'` -> `'vc1roll|C1_ROLL'` (the origin is kept in sources)."""
    names = [part.split(":", 1)[-1].strip() for part in field.split(";")]
    return "|".join(n for n in names if n)


def table_row(src: dict[str, str]) -> dict[str, str]:
    kind = src["kind"]
    if kind == "translation":
        axis = TRANSLATION_AXIS[src["visage_axis_code"]]
    elif kind == "rotation":
        axis = src["visage_axis"]
    else:
        axis = ""
    notes = src["notes"]
    if src["number"] in AXIS_OVERRIDES:
        axis, why = AXIS_OVERRIDES[src["number"]]
        notes = f"{why}. Research note: {notes}"
    return {
        "number": src["number"],
        "name": src["name"],
        "alt_names": _alt_names(src["alt_names"]),
        "joint": src["hanim_joint"] if kind != "extension" else "",
        "kind": kind,
        "dof": src["dof"] or "extension",
        "axis": axis,
        "group": src["bap_group"],
        "group_name": src["bap_group_name"],
        "bqp": src["bqp_standard"],
        "unit": UNITS[src["unit"]],
        "description": src["description"],
        "notes": notes,
        "sources": src["sources"],
    }


def layout_key(label: str) -> str:
    return next(key for prefix, key in LAYOUT_KEYS.items() if label.startswith(prefix))


def main() -> int:
    with open(SPEC / "bap_table.csv", newline="") as f:
        rows = [table_row(r) for r in csv.DictReader(f)]
    with open(HERE / "bap_table.csv", "w", newline="") as f:
        w = csv.DictWriter(f, TABLE_COLUMNS, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    with open(SPEC / "bap_legacy_layouts.csv", newline="") as f:
        legacy = list(csv.DictReader(f))
    with open(HERE / "legacy_layouts.csv", "w", newline="") as f:
        out = csv.writer(f, lineterminator="\n")
        out.writerow(["layout", "index", "name", "standard_number", "source"])
        for r in legacy:
            out.writerow([layout_key(r["layout"]), r["index"], r["name"], r["standard_number"],
                        r["layout"]])
    print(f"wrote {len(rows)} BAPs and {len(legacy)} legacy entries into {HERE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
