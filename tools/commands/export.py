"""Export motion to other tools, dispatched on the file suffixes:

  snhc export applause.bap -o out/applause.glb                  # glTF 2.0, one binary file
  snhc export applause.bap --body nancy.wrl -o out/nancy.gltf   # glTF JSON + out/nancy.bin
  snhc export applause.bap -o out/applause.bvh                  # BVH on the body's skeleton
  snhc export applause.bap -o out/applause.vrma                 # VRM Animation, for VRM apps
  snhc export applause.bap --body Michelle.glb -o out/m.glb     # an avatar, its textures kept
  snhc export walk.bvh --body nancy.wrl -o out/walk.bap         # BVH retargeted onto H-Anim
  snhc export idle_loop.vrma -o out/idle.bap                    # VRM Animation, the same way
  snhc export walk.bvh --body Michelle.glb -o out/walk.glb      # mocap on an avatar, as glTF
  snhc export sit.bap --unit vreng --layout vreng-old -o sit.bap   # a VREng file, standard

Any motion (.bap, .bvh, .vrma: read as `snhc play` reads it, a .bvh or .vrma retargeted onto
--body) goes to any of the outputs; the output's suffix decides the format.

glTF: the body as one skinned mesh, joints as nodes, one animation (a rotation channel per
moving joint, the root translation), in metres (model units x the body's metres_per_unit),
+Y up, facing +Z. BVH: H-Anim joint names, OFFSETs and positions in metres, angles in degrees
in the player's rotation order (Zrotation Xrotation Yrotation), Frame Time = 1 / fps. VRM
Animation (.vrma): the body's humanoid in the VRM T-pose, a rotation per VRM bone, the hips'
translation. --body is a content pack, a .wrl/.x3d model or a .glb/.gltf/.vrm avatar (default:
the built-in avatar). Warnings go to stderr, notes (what a .bvh's or .vrma's joints were
mapped to) to stdout; -q prints only errors. See docs/interchange.md and docs/avatars.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from snhc.content.errors import ConfigError, SnhcError
from snhc.content.printable import printable
from snhc.tools.commands import inputs
from snhc.tools.commands.options import add_reading_arguments

GLTF, BVH, BAP, VRMA = (".glb", ".gltf"), ".bvh", ".bap", ".vrma"
OUTPUTS = (*GLTF, BVH, VRMA, BAP)
LONG_CLIP = 2048  # frames: show a progress bar from here on


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("motion", type=Path,
                        help="the motion: a .bap, .bvh or .vrma file")
    parser.add_argument("-o", "--out", type=Path, required=True,
                        help="OUT.glb, OUT.gltf, OUT.bvh, OUT.vrma or OUT.bap")
    parser.add_argument("--body", default=None,
                        help="content pack, .wrl/.x3d model or .glb/.gltf/.vrm avatar "
                             "(default: the built-in avatar)")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="print nothing but errors (no progress, no warnings)")
    add_reading_arguments(parser)


def suffix(path: Path) -> str:
    return path.suffix.lower()


def run(args: argparse.Namespace) -> int:
    from snhc.engine.motion import MOTION_READERS

    source, target = suffix(args.motion), suffix(args.out)
    if not args.motion.is_file():  # a FIFO or a device would block the reader or never end
        what = "not a regular file" if args.motion.exists() else "no such file"
        raise SnhcError(f"{args.motion}: {what}")
    if source not in MOTION_READERS or target not in OUTPUTS:
        raise ConfigError(f"cannot export {source or 'a file without suffix'} to "
                          f"{target or 'a file without suffix'}: give a .bap, .bvh or .vrma "
                          "motion and OUT.glb, OUT.gltf, OUT.bvh, OUT.vrma or OUT.bap")
    _check_out(args, target)
    return _write_bap(args) if target == BAP else _export(args, target)


def _check_out(args: argparse.Namespace, target: str) -> None:
    """The output (and a .gltf's .bin) checked before any work: never the motion or the body
    file under any name, never through a link, never someone else's .bin (docs/architecture.md,
    "Outputs")."""
    from snhc.content.outputs import check_file
    from snhc.engine.gltf.buffer import check_gltf_output

    given = [args.motion, *([Path(args.body)] if args.body else [])]
    if target in GLTF:
        check_gltf_output(args.out, given)
    else:
        check_file(args.out, inputs=given)


def _export(args: argparse.Namespace, target: str) -> int:
    """Any motion on the body as glTF, BVH or VRM Animation."""
    import snhc
    from snhc.engine.video import Progress

    body = inputs.body(args, drawn=False)
    clip = inputs.motion(args, args.motion, body)
    bar = Progress(clip.num_frames, "writing" if target == BVH else "posing", quiet=args.quiet)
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
    if not args.quiet:
        print(printable(f"wrote {', '.join(map(str, written))} ({clip.num_frames} frames at "
                        f"{clip.fps:g} fps on {body.name or 'the body'}, {len(body.joints)} "
                        f"joints; {what})"))
    return 0


def _write_bap(args: argparse.Namespace) -> int:
    """Any motion as .bap: a .bvh or .vrma retargeted onto the body, a .bap as read (its
    --unit/--layout turned into the standard ones)."""
    from snhc.content.bap import write_bap

    body = inputs.body(args, drawn=False)
    clip = inputs.motion(args, args.motion, body)
    write_bap(clip, args.out)  # staged: an existing file is replaced only by a whole one
    onto = "" if suffix(args.motion) == BAP else f", retargeted onto {body.name or 'the body'}"
    if not args.quiet:
        print(printable(f"wrote {args.out} ({clip.num_frames} frames at {clip.fps:g} fps"
                        f"{onto})"))
    return 0
