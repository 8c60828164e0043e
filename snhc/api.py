"""The functions `import snhc` offers: thin, typed wrappers over the content and engine layers.

The `snhc` command is built on the same functions (see docs/api.md for a worked example).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from snhc.content.bap import BapClip
    from snhc.content.model import Body
    from snhc.engine.player import Player



def load_body(spec: str | Path | Body | None = None) -> Body:
    """A body from a content pack folder, a .wrl/.wrl.gz/.x3d model (converted on the fly), a
    rigged .glb/.gltf/.vrm avatar (docs/avatars.md), or None: the built-in avatar; loading
    warnings go to the `warnings` module. A Body passes through."""
    import warnings

    from snhc.content.load import load_body as _load
    from snhc.content.model import Body

    if isinstance(spec, Body):
        return spec
    body, notes = _load(spec)
    for note in notes:
        warnings.warn(note, stacklevel=2)
    return body


def read_bap(path: str | Path, **options) -> BapClip:
    """A whole `.bap` file as a clip; `options` are the reader's (`unit=`, `layout=`,
    `strict=`; see snhc.content.bap.read_bap)."""
    from snhc.content.bap import read_bap as _read

    return _read(path, **options)


def _clip(clip: str | Path | BapClip) -> BapClip:
    from snhc.content.bap import BapClip

    return clip if isinstance(clip, BapClip) else read_bap(clip)


def joint_positions(clip: str | Path | BapClip, body: str | Path | Body | None = None,
                    times: Sequence[float] | np.ndarray | None = None) -> np.ndarray:
    """(F, J, 3) world positions of the body's joint centres (model units, body frame), at each
    of the clip's frames, or at `times` in seconds (slerp between frames). Joint j is
    `body.joints[j]`."""
    from snhc.engine.pose import ClipBinding, JointGraph, forward_kinematics
    from snhc.engine.pose import joint_positions as _positions

    body = load_body(body)
    binding = ClipBinding(_clip(clip), JointGraph.from_body(body))
    if times is None:
        times = np.arange(binding.num_frames) / binding.fps
    pose = binding.sample(np.asarray(times, dtype=np.float64))
    return _positions(binding.graph, forward_kinematics(binding.graph, pose))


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

    return render_clip(_clip(clip), load_body(body), str(out), size=size, camera=camera,
                       frames=frames, progress=progress)


def play(clip: str | Path | BapClip, body: str | Path | Body | None = None, *,
         size: tuple[int, int] = (960, 720), camera: str = "front", speed: float = 1.0,
         loop: bool = False) -> Player:
    """Play the clip in a window in real time until Esc or close (needs a display)."""
    from snhc.engine.sources.bapfile import BapFileSource
    from snhc.engine.windowed import play_window

    source = BapFileSource(clip=_clip(clip))
    return play_window(source, load_body(body), size=size, camera=camera, speed=speed, loop=loop,
                       report=False)


def export_gltf(clip: str | Path | BapClip, body: str | Path | Body | None = None,
                out: str | Path = "out/clip.glb", *,
                progress: Callable[[int], None] | None = None) -> list[Path]:
    """Write the clip on the body as glTF 2.0: OUT.glb, or OUT.gltf with OUT.bin beside it; one
    skinned mesh, one animation, metres (docs/interchange.md). Returns the paths written."""
    from snhc.engine.gltf import export_gltf as _export

    return _export(_clip(clip), load_body(body), out, progress=progress)


def export_bvh(clip: str | Path | BapClip, body: str | Path | Body | None = None,
               out: str | Path = "out/clip.bvh", *,
               progress: Callable[[int], None] | None = None) -> Path:
    """Write the clip on the body's skeleton as BVH: H-Anim names, metres, degrees in the
    player's rotation order (docs/interchange.md). Returns the path written."""
    from snhc.engine.bvh.writer import write_bvh

    return write_bvh(_clip(clip), load_body(body), out, progress=progress)


def import_bvh(path: str | Path, body: str | Path | Body | None = None, *,
               fps: float | None = None) -> BapClip:
    """A .bvh motion retargeted onto the body (default: the built-in avatar) as a BapClip, at
    the file's frame rate or resampled to `fps`; what was mapped and left out is in
    clip.warnings (docs/interchange.md)."""
    from snhc.engine.bvh import import_bvh as _import

    return _import(path, load_body(body), fps=fps)


def export_vrma(clip: str | Path | BapClip, body: str | Path | Body | None = None,
                out: str | Path = "out/clip.vrma", *,
                progress: Callable[[int], None] | None = None) -> Path:
    """Write the clip as a VRM Animation (.vrma, the VRMC_vrm_animation extension): the body's
    humanoid in the VRM T-pose, a rotation per VRM bone and the hips' translation, for VRM
    apps to play (docs/avatars.md). Returns the path written."""
    from snhc.engine.gltf.vrma_out import export_vrma as _export

    return _export(_clip(clip), load_body(body), out, progress=progress)


def import_vrma(path: str | Path, body: str | Path | Body | None = None, *,
                fps: float | None = None) -> BapClip:
    """A .vrma (VRM Animation) retargeted onto the body as a BapClip, like import_bvh; what
    was mapped is the clip's last warning (docs/avatars.md)."""
    from snhc.engine.gltf.vrma_in import import_vrma as _import

    return _import(path, load_body(body), fps=fps)
