"""Play a motion (.bap, or .bvh or .vrma retargeted onto the body) in a window, in real time
at the file's frame rate.

  snhc play applause.bap [--body PACK|model.wrl] [--speed 0.5] [--loop]
  snhc play sit.bap --unit vreng --layout vreng-old     # a VREng file, in VREng's units
  snhc play walk.bvh --body nancy.wrl                   # mocap, retargeted onto Nancy
  snhc play applause.bap walk.bvh --crossfade 0.5       # one after the other, blended

Keys: space pause/resume, left/right step one frame, [ and ] halve/double the speed,
Home restart, L loop on/off, N neutral (a live tracker recalibrates), Esc quit.
Mouse: left-drag orbits, right-drag pans, wheel zooms.
The line at the top shows file, frame, time, speed and display fps. With no display it says so:
use `snhc render` to write a video instead. -v prints which joint each BAP drives first.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from snhc.tools.commands import inputs
from snhc.tools.commands.options import add_scene_arguments

KEYS_HELP = ("keys: space pause, left/right step, [ ] speed, Home restart, L loop, "
             "N neutral, Esc quit; mouse: drag orbit, right-drag pan, wheel zoom")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    inputs.add_sequence_arguments(parser)
    add_scene_arguments(parser, size="960x720")
    parser.add_argument("--speed", type=float, default=1.0,
                        help="playback speed factor, 1/8 to 8 (default 1)")
    parser.add_argument("--loop", action="store_true", help="loop the clip")
    parser.add_argument("--audio", type=Path, default=None, metavar="SOUND.wav",
                        help="a soundtrack played in step with the animation: pause, steps, "
                             "speed and loops follow the clock (silent with no audio device)")
    parser.add_argument("--vmc", default=None, metavar="HOST:PORT",
                        help="also send the first character's pose to a VMC receiver (OSC over "
                             "UDP) each drawn frame; see snhc stream --help")
    # test hooks, not shown in --help
    parser.add_argument("--screenshot", type=Path, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--screenshot-frame", type=int, default=10, help=argparse.SUPPRESS)
    parser.add_argument("--quit-after", type=float, default=None, help=argparse.SUPPRESS)


def run(args: argparse.Namespace) -> int:
    from snhc.content.errors import SnhcError
    from snhc.engine.clock import check_speed
    from snhc.engine.loop.window import NO_DISPLAY, has_display, play_window
    from snhc.engine.vmc import vmc_systems

    if not has_display():  # say so before loading anything
        raise SnhcError(NO_DISPLAY)
    check_speed(args.speed)
    body = inputs.body(args)
    source = inputs.main_source(args, body)
    also = inputs.sources(args, args.also, body)
    soundtrack = None
    if args.audio is not None:  # a bad file fails before the window opens
        from snhc.engine.soundtrack import open_soundtrack

        soundtrack = open_soundtrack(args.audio)
        if soundtrack is None:
            print(f"no audio device: playing {args.audio.name} silent", flush=True)
    if not args.quiet:
        print(KEYS_HELP, flush=True)
    player = play_window(source, body, size=args.size, camera=args.camera, speed=args.speed,
                         loop=args.loop, screenshot=args.screenshot,
                         screenshot_frame=args.screenshot_frame, quit_after=args.quit_after,
                         also=also, report=args.verbose, soundtrack=soundtrack,
                         systems=vmc_systems(args.vmc))
    if args.quiet:
        return 0
    clock = player.clock
    paused = " (paused)" if clock.paused else ""
    print(f"quit: {player.quit_reason} at frame {player.first + clock.frame}{paused}, "
          f"speed {clock.speed:g}x, "
          f"loop {'on' if clock.loop else 'off'}; {clock.ticks} frames drawn"
          f"{skipped(clock)}, {clock.late} late")
    view = player.engine.camera
    assert view is not None, "a played scene has a camera"
    print(f"view: yaw {math.degrees(view.yaw):.1f} deg, pitch {math.degrees(view.pitch):.1f} "
          f"deg, distance {view.distance:.4g} (model units)")
    return 0


def skipped(clock) -> str:
    """', 12 clip frames not shown (the window drew slower than the clip's rate)' or ''."""
    if not clock.dropped:
        return ""
    return (f", {clock.dropped} clip frames not shown (the window drew slower than the clip's "
            f"{clock.fps:g} fps)")
