"""The functions `import snhc` offers: thin, typed wrappers over the content and engine layers.

Every function that takes a body takes what `snhc.load_body` returns (a `LoadedBody`, which
is a `Body`), a `Body`, a spec `load_body` reads (a pack, a .wrl, a .x3d) or None (the built-in
avatar). Every function that takes a clip takes a `BapClip` or a motion file's path, opened by
`snhc.open_motion` (a .bvh is retargeted onto the body). Options are checked before any work:
a wrong type is a TypeError naming the argument, a value out of range a ConfigError (a
ValueError), a path that cannot take the output an OutputError; each says it in one line.

The `snhc` command is built on the same functions (see docs/api.md for a worked example).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from snhc.content.arguments import path_argument
from snhc.content.errors import ConfigError, SourceError
from snhc.content.load import load_body

if TYPE_CHECKING:
    from snhc.content.bap import BapClip
    from snhc.content.model import Body
    from snhc.engine.player import Player

MAX_POSITIONS_BYTES = 256 << 20  # what one joint_positions call returns at most
CHUNK = 4096  # times posed at once: bounds the (N, J, 4, 4) matrices behind the positions


def _clip(clip: str | Path | BapClip, body: Body) -> BapClip:
    from snhc.content.bap import BapClip
    from snhc.engine.motion import open_motion

    if isinstance(clip, BapClip):
        return clip
    return open_motion(path_argument(clip, "clip"), body=body)


def joint_positions(clip: str | Path | BapClip, body: str | Path | Body | None = None,
                    times: Sequence[float] | np.ndarray | None = None) -> np.ndarray:
    """(F, J, 3) world positions of the body's joint centres (model units, body frame), at each
    of the clip's frames, or at `times` in seconds (slerp between frames; a 1-D sequence of
    finite numbers). Joint j is `body.joints[j]`. At most MAX_POSITIONS_BYTES are returned at
    once: ask for a long take's times in parts."""
    from snhc.engine.pose import ClipBinding, JointGraph, forward_kinematics
    from snhc.engine.pose import joint_positions as _positions

    loaded = load_body(body)
    binding = ClipBinding(_clip(clip, loaded), JointGraph.from_body(loaded))
    joints = len(binding.graph.names)
    t = np.arange(binding.num_frames) / binding.fps if times is None else _times(times, joints)
    out = np.empty((len(t), joints, 3))
    for start in range(0, len(t), CHUNK):
        part = slice(start, start + CHUNK)
        pose = binding.sample(t[part])
        out[part] = _positions(binding.graph, forward_kinematics(binding.graph, pose))
    return out


def _times(times: Sequence[float] | np.ndarray, joints: int) -> np.ndarray:
    try:
        t = np.asarray(times, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError("times must be a sequence of numbers (seconds)") from None
    if t.ndim != 1:
        raise ConfigError(f"times must be one sequence of seconds (1-D), not shape {t.shape}")
    if not np.isfinite(t).all():
        k = int(np.flatnonzero(~np.isfinite(t))[0])
        raise ConfigError(f"times[{k}] is {t[k]}: every time must be a finite number of seconds")
    size = len(t) * joints * 3 * 8
    if size > MAX_POSITIONS_BYTES:
        raise ConfigError(f"times: {len(t):,} times x {joints} joints would be "
                          f"{size / 1e6:,.0f} MB of positions (at most "
                          f"{MAX_POSITIONS_BYTES / 1e6:.0f} MB at once): ask in parts")
    return t


def render(clip: str | Path | BapClip, body: str | Path | Body | None = None,
           out: str | Path = "out/clip.mp4", *, size: tuple[int, int] = (640, 480),
           camera: str = "front", frames: range | slice | None = None,
           progress: bool = False) -> Path:
    """Render the clip on the body, headless, to `out`: a .mp4, a .gif, or a folder (ending with
    "/", or existing) of PNG frames named by the file's frame numbers. `frames`: a range of those
    numbers (a file numbered 639.. renders range(639, 641) as its first two) or a slice of the
    clip's frames by position. The output appears only when complete; a path that cannot take
    it raises OutputError before anything is drawn. Returns the written path."""
    from snhc.engine.headless import render_clip
    from snhc.engine.render.camera import check_camera
    from snhc.engine.render.size import check_size

    size, camera = check_size(size), check_camera(camera)
    out = path_argument(out, "out") if not isinstance(out, str) else out  # keeps a trailing /
    loaded = load_body(body)
    return render_clip(_clip(clip, loaded), loaded, str(out), size=size, camera=camera,
                       frames=frames, progress=bool(progress))


def play(clip: str | Path | BapClip, body: str | Path | Body | None = None, *,
         size: tuple[int, int] = (960, 720), camera: str = "front", speed: float = 1.0,
         loop: bool = False) -> Player:
    """Play the clip in a window in real time until Esc or close (needs a display); `speed`
    is 1/8 to 8."""
    from snhc.engine.clock import check_speed
    from snhc.engine.render.camera import check_camera
    from snhc.engine.render.size import check_size
    from snhc.engine.sources.bapfile import BapFileSource
    from snhc.engine.windowed import play_window

    size, camera, speed = check_size(size), check_camera(camera), check_speed(speed)
    loaded = load_body(body)
    source = BapFileSource(clip=_clip(clip, loaded))
    return play_window(source, loaded, size=size, camera=camera, speed=speed,
                       loop=bool(loop), report=False)


def export_gltf(clip: str | Path | BapClip, body: str | Path | Body | None = None,
                out: str | Path = "out/clip.glb", *,
                progress: Callable[[int], None] | None = None) -> list[Path]:
    """Write the clip on the body as glTF 2.0: OUT.glb, or OUT.gltf with OUT.bin beside it; one
    skinned mesh, one animation, metres (docs/interchange.md). Any other suffix is refused
    (OutputError) before the work. Returns the paths written."""
    from snhc.engine.gltf import export_gltf as _export

    out = path_argument(out, "out")
    loaded = load_body(body)
    return _export(_clip(clip, loaded), loaded, out, progress=progress)


def export_bvh(clip: str | Path | BapClip, body: str | Path | Body | None = None,
               out: str | Path = "out/clip.bvh", *,
               progress: Callable[[int], None] | None = None) -> Path:
    """Write the clip on the body's skeleton as BVH: H-Anim names, metres, degrees in the
    player's rotation order (docs/interchange.md). `out` must end with .bvh (OutputError
    otherwise, before the work). Returns the path written."""
    from snhc.engine.bvh.writer import write_bvh

    out = path_argument(out, "out")
    loaded = load_body(body)
    return write_bvh(_clip(clip, loaded), loaded, out, progress=progress)


def import_bvh(path: str | Path, body: str | Path | Body | None = None, *,
               fps: float | None = None) -> BapClip:
    """A .bvh motion retargeted onto the body (default: the built-in avatar) as a BapClip, at
    the file's frame rate or resampled to `fps`: `open_motion` for a .bvh. What was mapped and
    left out is the clip's "bvh/mapping" note (docs/interchange.md)."""
    from snhc.engine.motion import open_motion

    path = path_argument(path, "path")
    if path.suffix.lower() != ".bvh":
        raise SourceError(f"{path}: import_bvh reads a .bvh file (open_motion reads any motion)")
    return open_motion(path, body=body, fps=fps)
