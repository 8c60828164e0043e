"""Stream a motion to a VMC receiver (OSC over UDP) in real time, without a window.

  snhc stream walk.bvh --vmc 127.0.0.1:39539 --loop
  snhc stream applause.bap --vmc 192.168.1.20:39539 --body nancy.wrl

MOTION is a .bap file (read with --unit/--layout), a .bvh or a .vrma (VRM Animation) file
(retargeted onto --body, the built-in avatar by default; --fps resamples it). Frame k goes out
at k / fps seconds after the start, at the clip's own rate: one OSC bundle per frame with
/VMC/Ext/OK, /VMC/Ext/T, /VMC/Ext/Root/Pos and a /VMC/Ext/Bone/Pos per Unity humanoid bone the
body has (metres, Unity's left-handed frame; the bone map and axis conversion are in
docs/interchange.md). Without --loop it stops after the last frame; Ctrl-C stops it any time.
It is the engine loop without a window or GL (`snhc.engine.loop.nosurface`), the engine's VMC
system sending.
"""

from __future__ import annotations

import argparse
import time

from snhc.content.printable import printable
from snhc.tools.commands import inputs
from snhc.tools.commands.options import add_reading_arguments


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("motion", help="the .bap, .bvh or .vrma file to send")
    parser.add_argument("--vmc", required=True, metavar="HOST:PORT",
                        help="the VMC receiver (port 39539 if only HOST is given)")
    parser.add_argument("--body", default=None,
                        help="content pack, .wrl/.x3d model or .glb/.gltf/.vrm avatar "
                             "(default: the built-in avatar)")
    parser.add_argument("--loop", action="store_true", help="start again after the last frame")
    parser.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    add_reading_arguments(parser)


def run(args: argparse.Namespace) -> int:
    from snhc.engine.loop.nosurface import stream
    from snhc.engine.sources.bapfile import BapFileSource
    from snhc.engine.vmc import VmcSender, VmcSystem, check_rate, parse_target

    host, port = parse_target(args.vmc)
    body = inputs.body(args, drawn=False)
    clip = inputs.motion(args, args.motion, body)
    check_rate(clip.fps)
    sender = VmcSender(host, port)
    if not args.quiet:
        print(f"streaming {printable(args.motion)} to {printable(host)}:{port}: "
              f"{clip.num_frames} frames at {clip.fps:g} fps ({clip.num_frames / clip.fps:.1f} s)"
              f"{', looping' if args.loop else ''}; Ctrl-C stops", flush=True)
    start = time.perf_counter()
    # the engine loop without a surface, at the clip's rate; its VMC system sends each frame
    stream(BapFileSource(clip=clip), body, systems=[VmcSystem(sender)], loop=args.loop)
    if not args.quiet:
        spent = time.perf_counter() - start
        print(f"sent {sender.sent} frames in {spent:.2f} s")
    return 0

