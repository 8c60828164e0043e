"""Head angles (camera view) -> head BAPs (the humanoid's frame), per the BAP table
(content/bap/bap_table.csv, docs/bap-files.md).

Camera-view angles: `roll_cw` is the head's clockwise tilt on screen, `turn_left` a turn of
the nose towards image-left (radians). The BAPs are in the
humanoid's frame (+X = its left, +Y up, +Z forward):

- skullbase_roll (48), axis +Z: positive tilts the head towards the humanoid's right
  shoulder (top of the head to −X);
- skullbase_torsion (49), axis +Y: positive turns the nose towards the humanoid's left (+X).

- skullbase_tilt (50), axis −X: positive pitches the head back (chin up), negative is a nod
  down. The background method does not emit it (a silhouette shortens the same way for a nod
  up and a nod down, so its sign cannot be measured); the face method does (`nod_down`).

A camera facing the user shows the user's right on image-left. So, in a plain (unmirrored)
image, a clockwise tilt moves the top of the head to the user's left: BAP 48 = −roll_cw, and
a nose going to image-left goes to the user's right: BAP 49 = −turn_left. A mirrored
("selfie") image flips both.
Value = round(angle_rad × 1e5), the BAP rotation unit. Angles are clamped to what a neck
can do (MAX_ROLL, MAX_TURN) so that a failed measurement cannot break the avatar's neck.
"""

from __future__ import annotations

import math

import numpy as np

from snhc.content.bap import NUM_BAPS, by_name

ROLL = by_name("skullbase_roll").number
TORSION = by_name("skullbase_torsion").number
TILT = by_name("skullbase_tilt").number
UNIT = 1e-5  # rad per BAP unit
MAX_ROLL = math.radians(60.0)
MAX_TURN = math.radians(70.0)
MAX_NOD = math.radians(45.0)
NBAPS_OUT = 186  # head BAPs are standard ones: files are written with 186-token masks


def head_mask(nod: bool = False) -> np.ndarray:
    """(296,) bool: the BAPs the tracker sets (with `nod`, skullbase_tilt too)."""
    mask = np.zeros(NUM_BAPS, dtype=bool)
    mask[[ROLL - 1, TORSION - 1]] = True
    mask[TILT - 1] = nod
    return mask


def head_values(roll_cw: float, turn_left: float, mirrored: bool = False,
                nod_down: float | None = None) -> np.ndarray:
    """(296,) int64 BAP values for camera-view head angles in radians (`nod_down`: the
    nose's pitch down, which a mirror does not change)."""
    side = 1.0 if mirrored else -1.0
    values = np.zeros(NUM_BAPS, dtype=np.int64)
    values[ROLL - 1] = round(side * _clamp(roll_cw, MAX_ROLL) / UNIT)
    values[TORSION - 1] = round(side * _clamp(turn_left, MAX_TURN) / UNIT)
    if nod_down is not None:
        values[TILT - 1] = round(-_clamp(nod_down, MAX_NOD) / UNIT)
    return values


def _clamp(angle: float, limit: float) -> float:
    return max(-limit, min(limit, angle))
