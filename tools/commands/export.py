"""Export motion to other tools, dispatched on the file suffixes:

  snhc export applause.bap -o out/applause.glb                  # glTF 2.0, one binary file
  snhc export applause.bap --body nancy.wrl -o out/nancy.gltf   # glTF JSON + out/nancy.bin
  snhc export applause.bap -o out/applause.bvh                  # BVH on the body's skeleton
  snhc export walk.bvh --body nancy.wrl -o out/walk.bap         # BVH retargeted onto H-Anim

glTF: the body as one skinned mesh, joints as nodes, one animation (a rotation channel per
moving joint, the root translation), in metres (model units x the body's metres_per_unit),
+Y up, facing +Z. BVH: H-Anim joint names, OFFSETs and positions in metres, angles in degrees
in the player's rotation order (Zrotation Xrotation Yrotation), Frame Time = 1 / fps.
--body is a content pack, a .wrl or a .x3d (default: the built-in avatar). Warnings go to
stderr, notes (what a .bvh's joints were mapped to) to stdout; -q prints only errors. See
docs/interchange.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from snhc.content.errors import ConfigError, SnhcError
from snhc.content.printable import printable
from snhc.tools.commands import inputs
from snhc.tools.commands.options import add_reading_arguments

GLTF, BVH, BAP = (".glb", ".gltf"), ".bvh", ".bap"
LONG_CLIP = 2048  # frames: show a progress bar from here on


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("motion", type=Path, help="the motion: a .bap file, or a .bvh to import")
    parser.add_argument("-o", "--out", type=Path, required=True,
                        help="OUT.glb, OUT.gltf or OUT.bvh (from a .bap); OUT.bap (from a .bvh)")
    parser.add_argument("--body", default=None,
                        help="content pack, .wrl or .x3d (default: the built-in avatar)")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="print nothing but errors (no progress, no warnings)")
    add_reading_arguments(parser)


def suffix(path: Path) -> str:
    return path.suffix.lower()


def run(args: argparse.Namespace) -> int:
    source, target = suffix(args.motion), suffix(args.out)
    if not args.motion.is_file():  # a FIFO or a device would block the reader or never end
        what = "not a regular file" if args.motion.exists() else "no such file"
        raise SnhcError(f"{args.motion}: {what}")
    if source == BAP and (target in GLTF or target == BVH):
        return _from_bap(args, target)
    if source == BVH and target == BAP:
        return _from_bvh(args)
    raise ConfigError(f"cannot export {source or 'a file without suffix'} to "
                      f"{target or 'a file without suffix'}: give .bap -> .glb/.gltf/.bvh or "
                      ".bvh -> .bap")


def _from_bap(args: argparse.Namespace, target: str) -> int:
    import snhc
    from snhc.engine.video import Progress

    body = inputs.body(args, drawn=False)
    clip = inputs.motion(args, args.motion, body)
    bar = Progress(clip.num_frames, "posing" if target in GLTF else "writing", quiet=args.quiet)
    update = bar.update if clip.num_frames >= LONG_CLIP else None
    try:
        if target in GLTF:
            written = snhc.export_gltf(clip, body, args.out, progress=update)
        else:
            written = [snhc.export_bvh(clip, body, args.out, progress=update)]
    finally:
        if update is not None:
            bar.close()
    what = "glTF 2.0, metres" if target in GLTF else "BVH, metres and degrees"
    if not args.quiet:
        print(printable(f"wrote {', '.join(map(str, written))} ({clip.num_frames} frames at "
                        f"{clip.fps:g} fps on {body.name or 'the body'}, {len(body.joints)} "
                        f"joints; {what})"))
    return 0


def _from_bvh(args: argparse.Namespace) -> int:
    from snhc.content.bap import write_bap
    from snhc.content.errors import OutputError

    body = inputs.body(args, drawn=False)
    clip = inputs.motion(args, args.motion, body)
    try:
        args.out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{args.out}: cannot write: {exc.strerror or exc}") from None
    write_bap(clip, args.out)
    if not args.quiet:
        print(printable(f"wrote {args.out} ({clip.num_frames} frames at {clip.fps:g} fps, "
                        f"retargeted onto {body.name or 'the body'})"))
    return 0
