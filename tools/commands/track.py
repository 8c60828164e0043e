"""Track a head in a video or a camera and emit head BAPs (skullbase roll and torsion).

  snhc track VIDEO [--out head.bap] [--debug-video dbg.mp4]
  snhc track --camera 0 --play

The first --reference-frames frames (default 150) must show the empty scene: they build the
background model. Then every frame with a person gives one .bap frame numbered by its video
frame index (the file is flushed as it goes: an interrupted run keeps what it tracked). The
first frames with a person are the neutral head (Default Ratio of the turn). --play drives
the avatar in the player window live while tracking. See docs/tracker.md.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from snhc.content.errors import SnhcError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("video", nargs="?", help="video file (or use --camera)")
    parser.add_argument("--camera", type=int, default=None, metavar="N", help="camera index")
    parser.add_argument("--out", type=Path, default=None,
                        help="the .bap to write (default: out/VIDEO_head.bap; none with --play)")
    parser.add_argument("--play", action="store_true",
                        help="drive the avatar in the player window live")
    parser.add_argument("--body", default=None, help="with --play: content pack or .wrl/.x3d")
    parser.add_argument("--size", default="160x120", metavar="WxH",
                        help="analysis size (default 160x120, the paper's)")
    parser.add_argument("--reference-frames", type=int, default=150, metavar="N",
                        help="empty-scene frames for the background model (default 150)")
    parser.add_argument("--alpha", type=float, default=None, metavar="A",
                        help="foreground threshold in reference deviations (default 4)")
    parser.add_argument("--start", type=int, default=0, metavar="FRAME",
                        help="skip to this video frame first (the reference starts there)")
    parser.add_argument("--mirrored", action="store_true",
                        help="the input is a mirror (selfie) view: swap the head's left and right")
    parser.add_argument("--debug-video", type=Path, default=None, metavar="DBG.mp4",
                        help="write the input with mask, region, centroid and axes drawn on it")
    parser.add_argument("--csv", type=Path, default=None, metavar="TABLE.csv",
                        help="per-frame measurements: raw and filtered angles and BAPs")
    parser.add_argument("--batch", type=int, default=32, help="frames analysed at once (files)")
    parser.add_argument("--verbose", "-v", action="store_true",
                        help="print the cost per stage (capture, mask, cleanup, moments, bap)")
    # test hooks for --play, not shown in --help
    parser.add_argument("--screenshot", type=Path, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--quit-after", type=float, default=None, help=argparse.SUPPRESS)


def _config(args: argparse.Namespace):
    from snhc.tracker.background import MAX_FRAMES
    from snhc.tracker.capture import parse_size
    from snhc.tracker.pipeline import TrackerConfig

    if not 1 <= args.reference_frames <= MAX_FRAMES:
        raise SnhcError(f"--reference-frames must be within 1..{MAX_FRAMES}, "
                        f"got {args.reference_frames}")
    config = TrackerConfig(size=parse_size(args.size), reference_frames=args.reference_frames,
                           mirrored=args.mirrored)
    if args.alpha is not None:
        if args.alpha <= 0:
            raise SnhcError(f"--alpha must be positive, got {args.alpha}")
        config.alpha = args.alpha
    return config


def _spec(args: argparse.Namespace) -> str | int:
    if (args.video is None) == (args.camera is None):
        raise SnhcError("give a VIDEO file or --camera N (one of them)")
    if args.start < 0:
        raise SnhcError(f"--start must be >= 0, got {args.start}")
    return args.camera if args.camera is not None else args.video


def _out_path(args: argparse.Namespace) -> Path | None:
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        return args.out
    if args.play:
        return None
    stem = f"camera{args.camera}" if args.camera is not None else Path(args.video).stem
    out = Path("out") / f"{stem}_head.bap"
    out.parent.mkdir(parents=True, exist_ok=True)
    return out


def run(args: argparse.Namespace) -> int:
    spec = _spec(args)
    config = _config(args)
    out = _out_path(args)
    if args.play:
        return _play(args, spec, config, out)
    import torch

    from snhc.tracker.capture import VideoSource
    from snhc.tracker.pipeline import Tracker
    from snhc.tracker.session import run_tracking

    torch.set_num_threads(1)
    try:
        source = VideoSource(spec, config.size)
    except SnhcError as exc:
        if out is None:
            raise
        _empty_bap(out)  # every ending leaves a valid file, even when nothing could be read
        raise SnhcError(f"{exc} ({out} is valid, 0 frames)") from None
    source.skip(args.start)
    report = run_tracking(source, Tracker(config), out=out, debug_video=args.debug_video,
                          csv=args.csv, batch=args.batch)
    _print_report(report, out, args)
    problem = report.problem()
    if problem:
        raise SnhcError(f"{problem} ({out or 'no file'} is valid, {report.tracked} frames)")
    return 0


def _empty_bap(out: Path) -> None:
    from snhc.content.bap import BapWriter
    from snhc.tracker.baps import NBAPS_OUT

    BapWriter(out, "snhc_head", 30.0, NBAPS_OUT).close()


def _play(args, spec, config, out: Path | None) -> int:
    from snhc.content.load import load_body
    from snhc.engine.windowed import NO_DISPLAY, has_display, play_window
    from snhc.tracker.live import TrackerSource

    if not has_display():
        raise SnhcError(NO_DISPLAY + "; or track to a file: snhc track VIDEO --out head.bap")
    source = TrackerSource(spec, config=config, out=out, debug_video=args.debug_video,
                           csv=args.csv, start_frame=args.start)
    body, warnings = load_body(args.body)
    for w in warnings:
        print(f"warning: {w}")
    player = play_window(source, body, report=args.verbose, screenshot=args.screenshot,
                         screenshot_frame=60, quit_after=args.quit_after)
    print(f"quit: {player.quit_reason}; {source.superseded} tracked frames superseded")
    if source.report is not None:
        _print_report(source.report, out, args)
    if source.error:
        raise SnhcError(source.error)
    return 0


def _print_report(report, out: Path | None, args: argparse.Namespace) -> None:
    print(report.summary())
    if report.first_found is not None:
        print(f"person first found at frame {report.first_found}")
    if out is not None:
        print(f"wrote {out} ({report.tracked} frames at {report.fps:g} fps)")
    for extra in (args.debug_video, args.csv):
        if extra is not None:
            print(f"wrote {extra}")
    if args.verbose and report.stage_ms:
        cost = ", ".join(f"{k} {v:.3f}" for k, v in report.stage_ms.items())
        print(f"ms per frame: {cost}")
