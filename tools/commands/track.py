"""Track a head in a video or a camera and emit head BAPs (skullbase roll and torsion).

  snhc track VIDEO [--out head.bap] [--debug-video dbg.mp4] [--csv table.csv]
  snhc track --device 0 --play

Two methods (--method, default auto). The background method (the paper's) learns the empty
scene from the first --reference-frames frames (default 150), then finds the person as what
differs from it. The face method needs no empty scene: the person may be in view from the
first frame. auto looks at the first --reference-frames frames: an empty, still scene picks
the background method, anything else the face method; it says which and why. With
--method background a reference phase that shows a person (or movement) stops the run.

Every frame with a person gives one .bap frame numbered by its video frame index. Outputs
are checked before anything is read, written under a hidden temporary name beside them
(flushed as it goes) and renamed at the end: an existing file is replaced only by a finished
run, and a run that tracked no frame writes no .bap; Ctrl-C keeps the partial files as
NAME.partial.EXT (exit status 130). The first frames
with a person are the neutral head. --play drives the avatar in the player window live
(window keys: N takes a new neutral, B learns the empty scene again). See docs/tracker.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from snhc.content.errors import ConfigError, SnhcError
from snhc.content.printable import printable

BATCH_MAX = 1024


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("video", nargs="?", help="video file (or use --device)")
    parser.add_argument("--device", type=int, default=None, metavar="N",
                        help="input device: camera index N")
    parser.add_argument("--method", choices=("auto", "background", "face"), default="auto",
                        help="background (needs an empty scene first), face (a person in view "
                             "from the start) or auto (decide from the first frames; default)")
    parser.add_argument("-o", "--out", type=Path, default=None,
                        help="the .bap to write (default: out/VIDEO_head.bap; none with --play)")
    parser.add_argument("--play", action="store_true",
                        help="drive the avatar in the player window live")
    parser.add_argument("--body", default=None,
                        help="with --play: content pack, .wrl/.x3d or .glb/.gltf/.vrm avatar")
    parser.add_argument("--vmc", default=None, metavar="HOST:PORT",
                        help="with --play: also send the avatar's pose (the tracked head) to a "
                             "VMC receiver (OSC over UDP) each drawn frame")
    parser.add_argument("--size", default=None, metavar="WxH",
                        help="analysis size (default: the method's own, 160x120 for the "
                             "background method as the paper, 320x240 for the face method)")
    parser.add_argument("--reference-frames", type=int, default=150, metavar="N",
                        help="empty-scene frames for the background model (default 150)")
    parser.add_argument("--alpha", type=float, default=None, metavar="A",
                        help="foreground threshold in reference deviations (default 4)")
    parser.add_argument("--start", type=int, default=0, metavar="FRAME",
                        help="skip to this video frame first (the reference starts there)")
    parser.add_argument("--mirrored", action="store_true",
                        help="the input is a mirror (selfie) view: swap the head's left and right")
    parser.add_argument("--debug-video", type=Path, default=None, metavar="DBG.mp4",
                        help="write the input with the measures drawn on it (.mp4, .gif)")
    parser.add_argument("--csv", type=Path, default=None, metavar="TABLE.csv",
                        help="per-frame measurements: raw and filtered angles and BAPs")
    parser.add_argument("--batch", type=int, default=32,
                        help="frames analysed at once (files; lowered for large sizes)")
    parser.add_argument("--verbose", "-v", action="store_true",
                        help="print the cost per stage (capture, mask, cleanup, moments, bap)")
    parser.add_argument("--quiet", "-q", action="store_true",
                        help="print errors only: no method line, progress or summary")
    # the old name of --device: say so rather than fail with "unrecognized arguments"
    parser.add_argument("--camera", default=None, help=argparse.SUPPRESS)
    # test hooks for --play, not shown in --help
    parser.add_argument("--screenshot", type=Path, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--quit-after", type=float, default=None, help=argparse.SUPPRESS)


def _config(args: argparse.Namespace):
    from snhc.tracker.capture import DEFAULT_SIZE, parse_size
    from snhc.tracker.pipeline import TrackerConfig

    size = parse_size(args.size) if args.size is not None else DEFAULT_SIZE
    fields = {"size": size, "reference_frames": args.reference_frames,
              "mirrored": args.mirrored}
    if args.alpha is not None:
        fields["alpha"] = args.alpha
    try:
        return TrackerConfig(**fields)
    except ConfigError as exc:  # name the option, not the field
        name = getattr(exc, "field", None)
        if name is None:
            raise
        raise ConfigError(f"--{name.replace('_', '-')} {getattr(exc, 'reason', exc)}") from None


def _spec(args: argparse.Namespace) -> str | int:
    if args.camera is not None:
        raise ConfigError("--camera N is now --device N (the input device; render's --camera "
                          "is a view)")
    if (args.video is None) == (args.device is None):
        raise ConfigError("give a VIDEO file or --device N (one of them)")
    if args.start < 0:
        raise ConfigError(f"--start must be >= 0, got {args.start}")
    if not 1 <= args.batch <= BATCH_MAX:
        raise ConfigError(f"--batch must be within 1..{BATCH_MAX}, got {args.batch}")
    if args.quit_after is not None and not args.quit_after > 0:
        raise ConfigError(f"--quit-after must be positive, got {args.quit_after}")
    return args.device if args.device is not None else args.video


def _outputs(args: argparse.Namespace, spec: str | int) -> Path | None:
    """The .bap path; every output checked against the input and the file system first."""
    from snhc.tracker.outputs import check_outputs

    out = args.out
    if out is None and not args.play:
        stem = f"device{spec}" if isinstance(spec, int) else Path(spec).stem
        out = Path("out") / f"{stem}_head.bap"
    check_outputs(out=out, debug_video=args.debug_video, csv=args.csv,
                  inputs=[] if isinstance(spec, int) else [Path(spec)])
    return out


def run(args: argparse.Namespace) -> int:
    if args.vmc is not None and not args.play:
        raise SnhcError("--vmc sends what the player draws: add --play")
    spec = _spec(args)
    config = _config(args)
    out = _outputs(args, spec)
    if args.play:
        return _play(args, spec, config, out)
    import torch

    from snhc.tracker.capture import VideoSource
    from snhc.tracker.method import choose_method, make_tracker, sized_for
    from snhc.tracker.session import run_tracking

    torch.set_num_threads(1)
    source = VideoSource(spec, config.size)  # a missing or undecodable input: nothing written
    try:
        source.skip(args.start)
        if source.ended is not None and not source.broken:
            raise ConfigError(f"--start {args.start} is past the end of {source.name} "
                              f"({source.index} frames)")
        choice = choose_method(source, config, args.method)
    except BaseException:
        source.close()
        raise
    if args.size is None:
        config = sized_for(choice, config, source)
    if not args.quiet:
        print(choice.line(), flush=True)
    tracker = make_tracker(choice, config)
    progress = _progress(source, args)
    try:
        report = run_tracking(source, tracker, out=out, debug_video=args.debug_video,
                              csv=args.csv, batch=args.batch,
                              progress=progress.update if progress else None)
    finally:
        if progress is not None:
            progress.close()
    _print_report(report, args)
    if report.interrupted:  # exit status 130, as for any Ctrl-C, and where the frames are
        kept = ", ".join(str(p) for p in report.written) or "no file"
        print(f"snhc track: interrupted after {report.tracked} tracked frames; the partial "
              f"output is kept in {kept}", file=sys.stderr)
        return 130
    problem = report.problem()
    if problem:
        bap = next((p for p in report.written if p.suffix == ".bap"), None)
        raise SnhcError(f"{problem} ({bap} holds what was written)" if bap else
                        f"{problem} (no .bap written{f'; {out} is as it was' if out else ''})")
    return 0


def _progress(source, args: argparse.Namespace):
    """A progress bar with rate and ETA for a file (engine.video.Progress: tqdm on a terminal)."""
    if args.quiet or source.is_camera:
        return None
    from snhc.engine.video import Progress

    total = max(0, (source.frame_count or 0) - args.start) or None
    return Progress(total or 0, label=f"tracking {source.name}")


def _play(args, spec, config, out: Path | None) -> int:
    from snhc.engine.loop.window import NO_DISPLAY, has_display, play_window
    from snhc.engine.vmc import vmc_systems
    from snhc.tools.commands import inputs
    from snhc.tracker.live import TrackerSource
    from snhc.tracker.method import method_size

    if not has_display():
        raise SnhcError(NO_DISPLAY + "; or track to a file: snhc track VIDEO --out head.bap")
    if args.size is None and args.method != "auto":  # auto: the source sizes after its choice
        config = dataclasses.replace(config, size=method_size(args.method))
    source = TrackerSource(spec, config=config, out=out, debug_video=args.debug_video,
                           csv=args.csv, start_frame=args.start, method=args.method,
                           own_size=args.size is None)
    body = inputs.body(args)
    player = play_window(source, body, report=args.verbose, screenshot=args.screenshot,
                         screenshot_frame=60, quit_after=args.quit_after,
                         systems=vmc_systems(args.vmc))
    if not args.quiet:
        print(f"quit: {player.quit_reason}; {source.superseded} tracked frames superseded")
        if source.choice is not None:
            print(source.choice.line())
        if args.verbose:
            print("status: " + " | ".join(source.statuses))
    if source.report is not None:
        _print_report(source.report, args)
    elif not args.quiet and not source.error:
        print("stopped while reading the reference frames, before tracking began: nothing "
              "tracked, nothing written")
    if source.error:
        raise SnhcError(source.error)
    return 0


def _print_report(report, args: argparse.Namespace) -> None:
    if args.quiet:
        return
    print(report.summary())
    if report.first_found is not None:
        print(f"person first found at frame {report.first_found}")
    for path in report.written:
        if path.suffix == ".bap":
            print(f"wrote {printable(str(path))} ({report.tracked} frames at {report.fps:g} fps)")
        else:
            print(f"wrote {printable(str(path))}")
    if args.verbose and report.stage_ms:
        cost = ", ".join(f"{k} {v:.3f}" for k, v in report.stage_ms.items())
        print(f"ms per frame: {cost}")
