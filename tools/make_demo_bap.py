"""Author the project's demo animation, content/default/demo.bap (what `snhc demo` plays).

    .venv/bin/python -m snhc.tools.make_demo_bap [--out content/default/demo.bap]

Eight seconds at 25 fps, standard 3.1 (186-token masks), values in 1e-5 rad: the right arm
rises to the side and waves, the head turns toward the waving hand and nods twice, the torso
sways a little, and the arm comes back down. Each curve is a chain of cosine-eased keyframes
in degrees, named with the BAP table's names. Each frame masks only the BAPs that changed.

Signs follow the table's axes (body frame: +X the humanoid's left, +Y up, +Z forward; the
pose layer composes a joint as R = Rz·Rx·Ry, twisting first):

* r_shoulder_abduct turns about +Z: the right arm hangs at -X, so lifting it sideways is
  NEGATIVE (l_shoulder_abduct would be positive).
* r_shoulder_twisting +90 (about -Y, the arm's long axis) turns the bent forearm from pointing
  forward to pointing outward, so with the arm abducted the forearm stands up; r_elbow_flexion
  (about -X; positive swings the forearm forward) then bends it in the body's frontal plane,
  and an oscillation of it is the wave.
* skullbase_torsion (+Y) positive turns the face toward the humanoid's left, so looking at the
  right hand is negative; skullbase_tilt (-X) negative nods the head down.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from snhc.content.bap import NUM_BAPS, NUM_STANDARD, BapClip, by_name
from snhc.tools.authored_bap import changed_masks, generator_main

FPS = 25
SECONDS = 8.0
OUT = Path(__file__).resolve().parent.parent / "content" / "default" / "demo.bap"

# name -> keyframes (seconds, degrees); cosine-eased between keys, held outside them.
KEYS: dict[str, list[tuple[float, float]]] = {
    # the right arm: rises to the side (0.5-1.6 s), waves, comes down (3.9-5.2 s)
    "r_shoulder_abduct": [(0.0, -6), (0.5, -6), (1.6, -100), (3.9, -100), (5.2, -6)],
    "r_shoulder_twisting": [(0.6, 0), (1.6, 90), (3.9, 90), (5.0, 0)],
    "r_shoulder_flexion": [(0.5, 0), (1.6, 15), (3.9, 15), (5.2, 0)],
    "r_elbow_flexion": [(0.5, 0), (1.6, 75), (3.9, 75), (5.2, 8), (7.6, 0)],
    "r_wrist_flexion": [(1.2, 0), (1.8, -10), (3.8, -10), (4.6, 0)],
    # the left arm relaxes a little away from the body and back
    "l_shoulder_abduct": [(0.0, 6), (2.0, 9), (6.0, 9), (7.6, 6)],
    "l_elbow_flexion": [(0.0, 0), (2.0, 12), (6.0, 12), (7.6, 0)],
    # the head: looks at the hand, back to the front, nods twice
    "skullbase_torsion": [(0.9, 0), (1.8, -25), (3.6, -25), (4.4, 0)],
    "skullbase_roll": [(0.9, 0), (1.8, 6), (3.6, 6), (4.4, 0)],  # a tilt toward the hand
    "skullbase_tilt": [(4.4, 0), (4.8, -16), (5.2, -2), (5.6, -16), (6.1, 0)],
}
# the wave: r_elbow_flexion +- WAVE_DEG at WAVE_HZ between these times (amplitude eased)
WAVE = (1.7, 3.8)
WAVE_HZ = 1.6
WAVE_DEG = 20.0
# the torso sway: a slow roll shared by the lumbar and thoracic spine
SWAY = {"vl3_roll": 2.5, "vt6_roll": 2.0}
SWAY_PERIOD = 4.0


def ease(t: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """0 before t0, 1 after t1, a half cosine between: zero velocity at both ends."""
    u = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * u)


def keyed(t: np.ndarray, keys: list[tuple[float, float]]) -> np.ndarray:
    """A chain of eased moves through (time, value) keys."""
    out = np.full_like(t, keys[0][1], dtype=np.float64)
    for (t0, v0), (t1, v1) in zip(keys, keys[1:], strict=False):
        out += (v1 - v0) * ease(t, t0, t1)
    return out


def window(t: np.ndarray, t0: float, t1: float, fade: float = 0.35) -> np.ndarray:
    return ease(t, t0, t0 + fade) * (1.0 - ease(t, t1 - fade, t1))


def curves(t: np.ndarray) -> dict[str, np.ndarray]:
    """Degrees per BAP name at times t."""
    out = {name: keyed(t, keys) for name, keys in KEYS.items()}
    out["r_elbow_flexion"] += (WAVE_DEG * window(t, *WAVE)
                               * np.sin(2 * np.pi * WAVE_HZ * (t - WAVE[0])))
    sway = np.sin(2 * np.pi * t / SWAY_PERIOD) * window(t, 0.3, SECONDS - 0.3, fade=1.0)
    for name, amplitude in SWAY.items():
        out[name] = amplitude * sway
    return out


def build() -> BapClip:
    frames = int(round(SECONDS * FPS))
    t = np.arange(frames) / FPS
    values = np.zeros((frames, NUM_BAPS), dtype=np.int64)
    for name, degrees in curves(t).items():
        values[:, by_name(name).number - 1] = np.rint(np.radians(degrees) * 1e5)
    masks = changed_masks(values)  # send only what changed; the rest holds
    return BapClip("3.1", "snhc_demo_wave", float(FPS), values, masks,
                   np.arange(frames, dtype=np.int64), NUM_STANDARD, source="make_demo_bap")


def main(argv: list[str] | None = None) -> int:
    return generator_main(str(__doc__), OUT, build, (
        "snhc demo: a friendly wave with the right arm, a head turn and two nods, a little "
        "torso sway", "authored by tools/make_demo_bap.py (cosine-eased keyframes)"))


if __name__ == "__main__":
    raise SystemExit(main())
