"""Author the project's idle animation, content/default/idle.bap (what plays under the live
head: `snhc track --play`).

    .venv/bin/python -m snhc.tools.make_idle_bap [--out content/default/idle.bap]

Eight seconds at 25 fps, standard 3.1 (186-token masks), values in 1e-5 rad and mm: a person
standing at ease. It breathes (two breaths: the chest lifts, the collarbones rise and the
arms hang on, the neck keeping the head level), shifts its weight from one leg to the other
and back (the pelvis moves 18 mm sideways, both legs swing about the hips so the feet stay
planted, the unloaded knee softens, the trunk leans over the loaded leg a little), and the
arms rest a little away from the body. It sets no head BAP (48-50): the head is the live
tracker's. Every curve is periodic in the clip's length, so looping it has no seam.

Signs follow the table's axes (body frame: +X the humanoid's left, +Y up, +Z forward):
*_abduct and *_roll turn about +Z (a positive turn lifts the humanoid's left side, so the
left collarbone rises with a positive value, the right with a negative one); *_tilt turns
about -X (positive leans back: an inhale lifts the chest; the thigh comes forward with a
positive *_hip_flexion, and a knee bends, its foot going back, with a negative *_knee_flexion,
as in the retargeted CMU walk); HumanoidRoot_tr_lateral is +X in millimetres (weight on the
left leg is positive).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from snhc.content.bap import NUM_BAPS, NUM_STANDARD, BapClip, by_name
from snhc.tools.authored_bap import changed_masks, generator_main

FPS = 25
SECONDS = 8.0
OUT = Path(__file__).resolve().parent.parent / "content" / "default" / "idle.bap"

BREATH = 4.0  # seconds a breath (15 a minute): two in the loop
SHIFT = SECONDS  # seconds for the weight to go left, right and back: one in the loop
SHIFT_MM = 18.0  # the pelvis's sideways travel each way
LEG_MM = 850.0  # hip to sole: the legs swing by asin(shift / leg) to keep the feet put
KNEE_DEG = 4.0  # the unloaded knee's softening
LEAN_DEG = 1.2  # the trunk over the loaded leg
CHEST_DEG = 1.4  # thoracic extension at the top of a breath
CLAVICLE_DEG = 2.5  # collarbones at the top of a breath
ARMS_DEG = 5.0  # the arms' rest away from the body
ELBOWS_DEG = 8.0


def curves(t: np.ndarray) -> dict[str, np.ndarray]:
    """Degrees (mm for the translation) per BAP name at times t."""
    breath = 0.5 - 0.5 * np.cos(2 * np.pi * t / BREATH)  # 0 exhaled .. 1 inhaled
    shift = np.sin(2 * np.pi * t / SHIFT)  # +1 weight on the left leg, -1 on the right
    lateral = SHIFT_MM * shift
    legs = -np.degrees(np.arcsin(lateral / LEG_MM))  # the feet go back under the hips' move
    l_knee = KNEE_DEG * (0.5 - 0.5 * shift) ** 2  # soft while unloaded
    r_knee = KNEE_DEG * (0.5 + 0.5 * shift) ** 2
    arm = ARMS_DEG - CLAVICLE_DEG * breath  # the arm hangs on as the collarbone lifts it
    return {
        "HumanoidRoot_tr_lateral": lateral,
        "l_hip_abduct": legs,
        "r_hip_abduct": legs,
        "l_knee_flexion": -l_knee,
        "r_knee_flexion": -r_knee,
        "l_hip_flexion": l_knee / 2,  # the thigh comes forward by half the knee's bend, so
        "r_hip_flexion": r_knee / 2,  # the foot stays where it was
        "vl3_roll": LEAN_DEG * shift,  # leans toward -X (right) as the pelvis goes left
        "vt6_tilt": CHEST_DEG * breath,
        "vc4_tilt": -CHEST_DEG * breath,  # the neck keeps the head's line
        "l_sternoclavicular_abduct": CLAVICLE_DEG * breath,
        "r_sternoclavicular_abduct": -CLAVICLE_DEG * breath,
        "l_shoulder_abduct": arm,
        "r_shoulder_abduct": -arm,
        "l_elbow_flexion": np.full_like(t, ELBOWS_DEG),
        "r_elbow_flexion": np.full_like(t, ELBOWS_DEG),
    }


def build() -> BapClip:
    frames = int(round(SECONDS * FPS))
    t = np.arange(frames) / FPS
    values = np.zeros((frames, NUM_BAPS), dtype=np.int64)
    for name, curve in curves(t).items():
        bap = by_name(name)
        scale = 1.0 if bap.kind == "translation" else math.pi / 180 * 1e5
        values[:, bap.number - 1] = np.rint(curve * scale)
    masks = changed_masks(values)  # send only what changed; the rest holds
    for name in curves(t[:1]):  # every channel the idle owns is set in frame 0, zero or not
        masks[0, by_name(name).number - 1] = True
    return BapClip("3.1", "snhc_idle", float(FPS), values, masks,
                   np.arange(frames, dtype=np.int64), NUM_STANDARD, source="make_idle_bap")


def main(argv: list[str] | None = None) -> int:
    return generator_main(str(__doc__), OUT, build, (
        "snhc idle: standing at ease, breathing, shifting the weight from leg to leg; no head "
        "BAPs (the live tracker drives the head)",
        "authored by tools/make_idle_bap.py (periodic curves: it loops without a seam)"))


if __name__ == "__main__":
    raise SystemExit(main())
