"""A BVH file as Blender writes it after importing another one (no Blender in the tests).

Blender's BVH add-on (io_anim_bvh, as in Blender 4.2 with its default options) imports a file
into an armature and exports the armature again; what changes on the way, as its
import_bvh.py and export_bvh.py do it:

* **Axes**: the importer turns the file from Y-up to Blender's Z-up (Rx(+90°), forward -Z to
  +Y) and bakes the turn into the armature, so the exported OFFSETs, positions and rotations
  are all turned: (x, y, z) -> (x, -z, y). The rest pose is the file's, seen in those axes.
* **Channels**: every bone that is not "connected" gets `CHANNELS 6 Xposition Yposition
  Zposition` and its three rotations; the importer connects a bone only where its parent's
  tail (the mean of the parent's children, as local offsets) equals its own offset, which in
  practice is never, so every joint has 6. The positions are the joint's local offset in
  every frame (the root's: its place).
* **Rotations**: in each bone's own order (the file's, "native"), the first listed outermost;
  Blender decomposes each frame's matrix in float32 and picks, of the two Euler solutions,
  the one nearer the previous frame's angles (from (0, 0, 0) before the first frame), each
  angle moved by whole turns towards its previous value.
* **Text**: tabs for indentation, `%.6f` numbers, `Frame Time: %.6f` (0.008333 for 120 fps).

`blender_export(bvh)` writes that text for a parsed file.
"""

from __future__ import annotations

import numpy as np

from snhc.engine.bvh.reader import Bvh
from snhc.engine.bvh.rotations import compose, euler

Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # Rx(+90°)


def compatible(angles: np.ndarray, previous: np.ndarray) -> np.ndarray:
    """Each angle moved by whole turns to within half a turn of the previous one."""
    return angles - 2 * np.pi * np.round((angles - previous) / (2 * np.pi))


def blender_eulers(m: np.ndarray, order: str) -> np.ndarray:
    """(F, 3) angles for (F, 3, 3) rotations in `order`, frame by frame as Blender picks them
    (module docstring), in float32 as Blender's matrices are."""
    m = m.astype(np.float32).astype(np.float64)
    first = euler(m, order)
    a, b, c = np.moveaxis(first, -1, 0)
    second = np.stack([a + np.pi, np.pi - b, c + np.pi], axis=-1)  # the same rotation
    axes = ["xyz".index(x) for x in order]
    assert np.allclose(compose(axes, second), compose(axes, first), atol=1e-9)
    out = np.empty_like(first)
    previous = np.zeros(3)
    for f in range(len(m)):
        one, two = compatible(first[f], previous), compatible(second[f], previous)
        out[f] = one if np.abs(one - previous).sum() <= np.abs(two - previous).sum() else two
        previous = out[f]
    return out


def blender_export(bvh: Bvh) -> str:
    """The text Blender's exporter writes for `bvh` imported into Blender (module docstring)."""
    local = Z_UP @ bvh.local_rotations() @ Z_UP.T
    trans = bvh.local_translations() @ Z_UP.T
    lines = ["HIERARCHY"]
    columns = []
    children: dict[int, list[int]] = {}
    for b, joint in enumerate(bvh.joints):
        children.setdefault(joint.parent, []).append(b)

    def write(b: int, depth: int) -> None:
        pad, joint = "\t" * depth, bvh.joints[b]
        order = joint.rotation_order() if len(joint.rotation_order()) == 3 else "xyz"
        rotations = " ".join(f"{a.upper()}rotation" for a in order)
        offset = Z_UP @ joint.offset
        lines.extend([f"{pad}{'ROOT' if b == 0 else 'JOINT'} {joint.name}", f"{pad}{{",
                      f"{pad}\tOFFSET {offset[0]:.6f} {offset[1]:.6f} {offset[2]:.6f}",
                      f"{pad}\tCHANNELS 6 Xposition Yposition Zposition {rotations}"])
        columns.append(trans[:, b])
        columns.append(np.degrees(blender_eulers(local[:, b], order)))
        for child in children.get(b, []):
            write(child, depth + 1)
        if joint.end is not None:
            end = Z_UP @ joint.end
            lines.extend([f"{pad}\tEnd Site", f"{pad}\t{{",
                          f"{pad}\t\tOFFSET {end[0]:.6f} {end[1]:.6f} {end[2]:.6f}", f"{pad}\t}}"])
        lines.append(f"{pad}}}")

    write(0, 0)
    motion = np.concatenate(columns, axis=1)
    lines += ["MOTION", f"Frames: {bvh.num_frames}", f"Frame Time: {bvh.frame_time:.6f}"]
    lines += [" ".join(f"{v:.6f}" for v in row) + " " for row in motion]
    return "\n".join(lines) + "\n"
