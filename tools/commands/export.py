"""Export motion to other tools, dispatched on the file suffixes:

  snhc export applause.bap -o out/applause.glb                  # glTF 2.0, one binary file
  snhc export applause.bap --body nancy.wrl -o out/nancy.gltf   # glTF JSON + out/nancy.bin
  snhc export applause.bap -o out/applause.bvh                  # BVH on the body's skeleton
  snhc export applause.bap -o out/applause.vrma                 # VRM Animation, for VRM apps
  snhc export applause.bap --body Michelle.glb -o out/m.glb     # an avatar, its textures kept
  snhc export walk.bvh --body nancy.wrl -o out/walk.bap         # BVH retargeted onto H-Anim
  snhc export idle_loop.vrma -o out/idle.bap                    # VRM Animation, the same way

glTF: the body as one skinned mesh, joints as nodes, one animation (a rotation channel per
moving joint, the root translation), in metres (model units x the body's metres_per_unit),
+Y up, facing +Z. BVH: H-Anim joint names, OFFSETs and positions in metres, angles in degrees
in the player's rotation order (Zrotation Xrotation Yrotation), Frame Time = 1 / fps. VRM
Animation (.vrma): the body's humanoid in the VRM T-pose, a rotation per VRM bone, the hips'
translation. --body is a content pack, a .wrl/.x3d model or a .glb/.gltf/.vrm avatar (default:
the built-in avatar). See docs/interchange.md and docs/avatars.md.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from snhc.content.errors import ConfigError, OutputError, SnhcError
from snhc.tools.commands.options import add_reading_arguments

if TYPE_CHECKING:
    from snhc.content.model import Body

GLTF, BVH, BAP, VRMA = (".glb", ".gltf"), ".bvh", ".bap", ".vrma"
LONG_CLIP = 2048  # frames: show a progress bar from here on


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("motion", type=Path,
                        help="the motion: a .bap file, or a .bvh or .vrma to import")
    parser.add_argument("-o", "--out", type=Path, required=True,
                        help="OUT.glb, OUT.gltf, OUT.bvh or OUT.vrma (from a .bap); OUT.bap "
                             "(from a .bvh or .vrma)")
    parser.add_argument("--body", default=None,
                        help="content pack, .wrl/.x3d model or .glb/.gltf/.vrm avatar "
                             "(default: the built-in avatar)")
    parser.add_argument("--fps", type=float, default=None,
                        help=".bvh/.vrma -> .bap only: resample to N frames per second "
                             "(default: the file's own rate)")
    add_reading_arguments(parser)


def suffix(path: Path) -> str:
    return path.suffix.lower()


def run(args: argparse.Namespace) -> int:
    source, target = suffix(args.motion), suffix(args.out)
    if not args.motion.is_file():
        raise SnhcError(f"{args.motion}: no such file")
    if source == BAP and (target in GLTF or target in (BVH, VRMA)):
        return _from_bap(args, target)
    if source in (BVH, VRMA) and target == BAP:
        return _from_bvh(args)
    raise ConfigError(f"cannot export {source or 'a file without suffix'} to "
                      f"{target or 'a file without suffix'}: give .bap -> .glb/.gltf/.bvh/.vrma "
                      "or .bvh/.vrma -> .bap")


def _body(spec: str | None) -> Body:
    """The body, with the converter's warnings on stderr as the other commands print them."""
    from snhc.content.load import load_body

    body, warnings = load_body(spec)
    for warning in warnings:
        print(f"warning: {warning}", file=sys.stderr)
    return body


def _from_bap(args: argparse.Namespace, target: str) -> int:
    import snhc
    from snhc.engine.video import Progress

    if args.fps is not None:
        raise ConfigError("--fps applies to .bvh -> .bap only (a .bap keeps its own rate)")
    logging.getLogger("snhc.bap").setLevel(logging.ERROR)  # its warnings are printed below
    clip = snhc.read_bap(args.motion, unit=args.unit, layout=args.layout)
    for warning in clip.warnings:
        print(f"note: {warning}")
    body = _body(args.body)
    bar = Progress(clip.num_frames, "writing" if target == BVH else "posing")
    update = bar.update if clip.num_frames >= LONG_CLIP else None
    try:
        if target in GLTF:
            written = snhc.export_gltf(clip, body, args.out, progress=update)
        elif target == VRMA:
            written = [snhc.export_vrma(clip, body, args.out, progress=update)]
        else:
            written = [snhc.export_bvh(clip, body, args.out, progress=update)]
    finally:
        if update is not None:
            bar.close()
    what = {VRMA: "VRM Animation, T-pose, metres", BVH: "BVH, metres and degrees"}.get(
        target, "glTF 2.0, metres")
    print(f"wrote {', '.join(map(str, written))} ({clip.num_frames} frames at {clip.fps:g} fps "
          f"on {body.name or 'the body'}, {len(body.joints)} joints; {what})")
    return 0


def _from_bvh(args: argparse.Namespace) -> int:
    """A .bvh or .vrma retargeted onto the body, written as .bap."""
    from snhc.content.bap import write_bap
    from snhc.engine.bvh import import_bvh
    from snhc.engine.gltf.vrma_in import import_vrma

    if args.fps is not None and not args.fps > 0:
        raise ConfigError(f"--fps {args.fps:g}: the frame rate must be positive")
    body = _body(args.body)
    reader = import_vrma if suffix(args.motion) == VRMA else import_bvh
    clip = reader(args.motion, body, fps=args.fps)
    for warning in clip.warnings:
        print(f"note: {warning}")
    try:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        write_bap(clip, args.out)
    except OSError as exc:
        raise OutputError(f"{args.out}: cannot write: {exc.strerror or exc}") from None
    print(f"wrote {args.out} ({clip.num_frames} frames at {clip.fps:g} fps, retargeted onto "
          f"{body.name or 'the body'})")
    return 0
