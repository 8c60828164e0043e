"""Warnings about a `.bap` file that reads but looks odd: a header that disagrees with the
frames, or signs that it is one of VREng's own files (its private 3.2 unit, its pre-2024
numbering). Each warning says which reader option would read it right (docs/bap-files.md).
"""

from __future__ import annotations

import re

import numpy as np

from snhc.content.bap.clip import BapHeader
from snhc.content.bap.layouts import LAYOUTS
from snhc.content.bap.table import BAPS
from snhc.content.diagnostics import Diagnostic

_ROOT_IN_OLD_VRENG = np.arange(170, 176) - 1  # VREng-old HumanoidRoot slots = standard fingers
_OTHER_FINGERS = np.r_[np.arange(123, 170), np.arange(176, 181)] - 1
_VRENG_NOTE = re.compile(r"#\s*bap\s+\d+")  # VREng's own comment style


def file_warnings(header: BapHeader, masks: np.ndarray, numbers: np.ndarray,
                  values: np.ndarray, comments: list[str], unit: str, layout: str,
                  file: str = "") -> list[Diagnostic]:
    """Warnings about a file that reads but looks odd."""
    found: list[Diagnostic] = []

    def warn(code: str, message: str) -> None:
        found.append(Diagnostic(code, message, file))

    frames = len(numbers)
    if header.nframes != frames:
        warn("bap/header-count",
             f"the header declares {header.nframes} frames; the file holds {frames}")
    if header.version not in ("3.1", "3.2"):
        warn("bap/version", f"version {header.version!r} is not a BAP version (3.1 or 3.2)")
    if frames > 1 and (np.diff(numbers) <= 0).any():
        k = int(np.flatnonzero(np.diff(numbers) <= 0)[0]) + 1
        warn("bap/frame-order", f"frame numbers do not increase (frame index {k}: "
                                f"{numbers[k - 1]} -> {numbers[k]})")
    if unit == "vreng" and header.version != "3.2":
        warn("bap/vreng-unit-version", f"unit='vreng' is VREng's unit for 3.2 files; VREng "
             f"reads version {header.version!r} rotations in the standard unit (1e-5 rad), so "
             f"scaling them by pi was probably wrong")
    if unit == "standard" and header.version == "3.2" and _looks_vreng(masks, values, comments):
        warn("bap/looks-vreng-unit", "this looks like a VREng-authored 3.2 file: VREng reads "
             "3.2 values in its own unit (1e5 = 180 degrees); if so, read it with unit='vreng'")
    used = np.asarray(masks.any(axis=0))
    sweep = _old_vreng_sweep(header.name, np.flatnonzero(values.any(axis=0)) + 1)
    if layout == "standard" and sweep:
        warn("bap/looks-vreng-sweep", sweep)
    if layout == "standard" and used[_ROOT_IN_OLD_VRENG].any() and not used[_OTHER_FINGERS].any():
        warn("bap/looks-vreng-old", "BAPs among 170-175 move without any other finger BAP: "
             "this looks like VREng's pre-2024 numbering (HumanoidRoot at 170-175); if so, read "
             "it with layout='vreng-old'")
    return found


def _old_vreng_sweep(name: str, moving: np.ndarray) -> str:
    """VREng's 2020 single-BAP test sweeps are named `N.bap` and move only position N. From 48
    on that position is in VREng's pre-2024 numbering: the 19 named sweeps past 47 (c1_roll.bap
    is '48.bap', l1_tilt.bap '107.bap', ...) all fit it, none the standard one."""
    number = re.fullmatch(r"(\d+)\.bap", name)
    if number is None or moving.tolist() != [int(number.group(1))]:
        return ""
    position = int(number.group(1))
    old = LAYOUTS["vreng-old"].to_standard.get(position)
    if position < 48 or old is None:
        return ""
    return (f"this looks like one of VREng's single-BAP test sweeps ('{name}' moves only BAP "
            f"{position}), which use VREng's pre-2024 numbering: there position {position} is "
            f"{BAPS[old - 1].name}; if so, read it with layout='vreng-old'")


def _looks_vreng(masks: np.ndarray, values: np.ndarray, comments: list[str]) -> bool:
    """Evidence for VREng's private 3.2 unit: VREng's files carry no comments or only its
    `# bap 186 RT_BODY_TILT` notes, or their angles sit on its 5-degree grid (2777.8 units)."""
    if not masks.any():
        return False
    if all(_VRENG_NOTE.match(c) for c in comments):
        return True
    used = values[masks]
    used = used[used != 0]
    step = 1e5 / 36  # 5 degrees in VREng's unit
    on_grid = np.abs(used - np.rint(used / step) * step) <= 1
    return len(used) > 0 and bool(on_grid.mean() >= 0.5)
