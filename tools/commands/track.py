"""Track a head in a video or a camera and emit head BAPs (skullbase roll and torsion).

  snhc track VIDEO [--out head.bap] [--debug-video dbg.mp4] [--csv table.csv]
  snhc track --device 0 --play            # live: your head drives the avatar, which breathes
  snhc track --device /dev/video2 --play --body-clip walk.bvh --view body
  snhc track --list-devices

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
(window keys: N takes a new neutral, B learns the empty scene again): live, auto looks for a
face first and tracks at once when it sees one; only with no face in view does it learn the
empty scene. Under the live head the body plays --body-clip (the built-in idle: breathing, a
weight shift), and the window shows head and shoulders (--view body: the whole figure).

A measure that cannot be trusted on a frame (the face cut by the frame, too close, lost) holds
its last trusted value; the summary says how many frames were measured and held, and why
("measured 1,004 of 1,008 frames, held 4 (cut by the frame 4)"). When fewer than half of the
frames since the face (person) was found were measured, the run fails (exit status 1) with one
line saying why and what to try; the .bap holds what was written.

The tracker is the `tracker` extra (torch, OpenCV, dlib): without it this command says how
to install it. See docs/tracker.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

from snhc.content.errors import ConfigError, OutputError, SnhcError
from snhc.content.printable import printable

BATCH_MAX = 1024
IDLE_BAP = Path(__file__).resolve().parents[2] / "content" / "default" / "idle.bap"
VIEWS = ("head", "body")
LIVE_WINDOW = "640x480"


def parse_window_size(text: str) -> tuple[int, int]:
    from snhc.tools.commands.options import parse_size

    return parse_size(text)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("video", nargs="?", help="video file (or use --device)")
    parser.add_argument("--device", default=None, metavar="N|/dev/videoN",
                        help="input device: camera number N or its device path")
    parser.add_argument("--list-devices", action="store_true",
                        help="list the cameras (video4linux devices) and exit")
    parser.add_argument("--method", choices=("auto", "background", "face"), default="auto",
                        help="background (needs an empty scene first), face (a person in view "
                             "from the start) or auto (decide from the first frames; default)")
    parser.add_argument("-o", "--out", type=Path, default=None,
                        help="the .bap to write (default: out/VIDEO_head.bap; none with --play)")
    parser.add_argument("--play", action="store_true",
                        help="drive the avatar in the player window live")
    parser.add_argument("--body", default=None,
                        help="with --play or --vmc: content pack, .wrl/.x3d or "
                             ".glb/.gltf/.vrm avatar")
    parser.add_argument("--body-clip", default=None, metavar="FILE|none",
                        help="with --play or --vmc: the motion (.bap, .bvh or .vrma, looping) "
                             "the body plays under the live head (default: the built-in idle, "
                             "breathing and shifting its weight; none: the body stands still)")
    parser.add_argument("--view", choices=VIEWS, default="head",
                        help="with --play: the window's camera, head and shoulders (default) "
                             "or the whole body")
    parser.add_argument("--window-size", default=LIVE_WINDOW, type=parse_window_size,
                        metavar="WxH",
                        help=f"with --play: the window's size in pixels (default {LIVE_WINDOW}: "
                             "a software rasterizer draws a 960x720 close-up at half the rate, "
                             "docs/tracker.md)")
    parser.add_argument("--vmc", default=None, metavar="HOST:PORT",
                        help="send the live avatar's pose to a VMC receiver (OSC over UDP) "
                             "at the camera's rate, each tracked frame as soon as it is "
                             "measured: without --play no window opens; with it the window "
                             "does not hold the stream back")
    parser.add_argument("--size", default=None, metavar="WxH",
                        help="analysis size: its long side bounds the frame's, the aspect "
                             "ratio is the input's (default: the method's own, 160x120 for the "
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
    from snhc.tracker.devices import parse_device

    if args.camera is not None:
        raise ConfigError("--camera N is now --device N (the input device; render's --camera "
                          "is a view)")
    if (args.video is None) == (args.device is None):
        raise ConfigError("give a VIDEO file or --device N (one of them)")
    if args.device is not None:
        args.device = parse_device(args.device)
    if args.start < 0:
        raise ConfigError(f"--start must be >= 0, got {args.start}")
    if not 1 <= args.batch <= BATCH_MAX:
        raise ConfigError(f"--batch must be within 1..{BATCH_MAX}, got {args.batch}")
    live = args.play or args.vmc is not None
    for name, value in (("--body", args.body), ("--body-clip", args.body_clip)):
        if value is not None and not live:  # not silently ignored: a file run writes the head
            raise ConfigError(f"{name} is the live avatar's (with --play or --vmc); a run "
                              "into a .bap writes only the head's BAPs")
    if args.quit_after is not None and not args.quit_after > 0:
        raise ConfigError(f"--quit-after must be positive, got {args.quit_after}")
    return args.device if args.device is not None else args.video


def _outputs(args: argparse.Namespace, spec: str | int) -> Path | None:
    """The .bap path; every output checked against the input and the file system first."""
    from snhc.tracker.outputs import check_outputs

    out = args.out
    camera, path = args.device is not None, Path(str(spec))
    if out is None and not args.play and args.vmc is None:  # live: no file unless asked
        stem = f"device{path.name.removeprefix('video')}" if camera else path.stem
        out = Path("out") / f"{stem}_head.bap"
    check_outputs(out=out, debug_video=args.debug_video, csv=args.csv,
                  inputs=[] if camera else [path])
    return out


def _open_camera(args: argparse.Namespace, spec: str | int):
    """The camera of --device, opened (a missing or busy one is one line within 2 s), or
    None for a video file."""
    if args.device is None:
        return None
    from snhc.tracker.capture import DEFAULT_SIZE, VideoSource, parse_size

    size = DEFAULT_SIZE if args.size is None else parse_size(args.size)
    return VideoSource(spec, size)


def _list_devices() -> int:
    from snhc.tracker.devices import LINUX, list_devices

    if not LINUX:
        print("cameras are listed on Linux (video4linux) only; try --device 0, 1, ...")
        return 0
    devices = list_devices()
    if not devices:
        print("no camera found (no /dev/video* device on this machine); a video file stands "
              "in for one: snhc track VIDEO --play")
    for d in devices:
        print(f"{d.index if d.index is not None else '-':>3}  {d.line()}")
    return 0


def run(args: argparse.Namespace) -> int:
    from snhc.tracker import extra

    if args.list_devices:
        return _list_devices()
    extra.require("snhc track")  # one line saying how to install it, not a traceback
    spec = _spec(args)
    camera = _open_camera(args, spec)  # before torch (seconds to import): it answers at once
    try:
        config = _config(args)
        out = _outputs(args, spec)
    except BaseException:
        if camera is not None:
            camera.close()
        raise
    if args.play:
        return _play(args, spec, camera, config, out)
    if args.vmc is not None:
        return _stream(args, camera or spec, config, out)
    from snhc.tracker.capture import VideoSource

    # a missing or undecodable input: nothing written
    source = camera or VideoSource(spec, config.size)
    import torch

    from snhc.tracker.method import choose_method, make_tracker, sized_for
    from snhc.tracker.session import run_tracking

    torch.set_num_threads(1)
    try:
        source.skip(args.start)
        if source.ended is not None and not source.broken:
            raise ConfigError(f"--start {args.start} is past the end of {source.name} "
                              f"({source.index} frames)")
        choice = choose_method(source, config, args.method)
    except BaseException:
        source.close()
        raise
    config = sized_for(choice, config, source, own_size=args.size is None)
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
    problem = _failure(report, out)
    if problem:
        raise SnhcError(problem)
    return 0


def _failure(report, out: Path | None) -> str | None:
    """Why the run failed and where what it tracked is (`TrackReport.problem` and the .bap),
    the one line a file run and a live one end with; None when it did not fail."""
    problem = report.problem()
    if not problem:
        return None
    bap = next((p for p in report.written if p.suffix == ".bap"), None)
    if bap is not None:
        return f"{problem} ({printable(str(bap))} holds what was written)"
    return f"{problem} (no .bap written; {printable(str(out))} is as it was)" if out else problem


def _progress(source, args: argparse.Namespace):
    """A progress bar with rate and ETA for a file (engine.video.Progress: tqdm on a terminal)."""
    if args.quiet or source.is_camera:
        return None
    from snhc.engine.video import Progress

    total = max(0, (source.frame_count or 0) - args.start) or None
    return Progress(total or 0, label=f"tracking {source.name}")


def _tracker_options(args, config, out: Path | None) -> dict:
    """The live tracker's arguments, at the asked method's own size."""
    from snhc.tracker.method import method_size

    if args.size is None and args.method != "auto":  # auto: the source sizes after its choice
        config = dataclasses.replace(config, size=method_size(args.method))
    return {"config": config, "out": out, "debug_video": args.debug_video, "csv": args.csv,
            "start_frame": args.start, "method": args.method, "own_size": args.size is None}


def _live_source(args, spec, config, out: Path | None):
    """The tracker as a live source in this process (no window beside it)."""
    from snhc.tracker.live import TrackerSource

    # Two threads share the interpreter (the tracker, the VMC stream): a thread woken by a new
    # pose gets its turn within 0.5 ms, not Python's default 5 ms (measured: the pose's VMC
    # packet out 2.7 ms after it is published, against 5.2 ms).
    sys.setswitchinterval(0.0005)
    return TrackerSource(spec, **_tracker_options(args, config, out))


def _vmc(args: argparse.Namespace, source, body):
    """The VMC stream of the live avatar: the no-surface engine loop at the tracker's pace
    (`LiveTimer`: each tracked frame sent as soon as it is measured, the body clip's motion
    at the camera's rate between them), on an engine and a mixer of its own."""
    from snhc.engine.loop.nosurface import StreamThread
    from snhc.engine.loop.timers import LiveTimer
    from snhc.engine.vmc import VmcSender, VmcSystem, parse_target

    host, port = parse_target(args.vmc)
    sender = VmcSender(host, port)
    return StreamThread(_under(args, source, body), body, systems=[VmcSystem(sender)],
                        timer=LiveTimer(source)), sender


def _stream(args, spec, config, out: Path | None) -> int:
    """--vmc without --play: no window, no GL; the stream until the input ends or Ctrl-C."""
    from snhc.tools.commands import inputs

    source = _live_source(args, spec, config, out)
    body = inputs.body(args, drawn=False)
    vmc, sender = _vmc(args, source, body)
    if not args.quiet:
        print(f"streaming the tracked head from {printable(source.input_name)} to "
              f"{printable(sender.target)} at its rate ({source.fps:g} fps), no window; "
              "Ctrl-C stops", flush=True)
    reason = vmc.run()
    return _finish(args, source, f"{reason}; {source.pushed} head poses tracked, "
                   f"{sender.sent} VMC frames sent", vmc.error, out)


def _play(args, spec, camera, config, out: Path | None) -> int:
    """--play: the window here, the tracker (and the VMC stream) in a process of its own
    (`tracker.process`: the window's GL calls hold the interpreter, which would slow both)."""
    from snhc.engine.loop.window import has_display, play_window
    from snhc.tools.commands import inputs
    from snhc.tracker.process import LiveOptions, TrackerProcess

    if not has_display():
        raise SnhcError("no display to open a window on ($DISPLAY is not set); track to a "
                        "file instead: snhc track VIDEO --out head.bap, or stream without a "
                        "window: snhc track --device 0 --vmc HOST:PORT")
    if args.vmc is not None:  # a bad target is one line now, not in the child
        from snhc.engine.vmc import VmcSender, parse_target

        VmcSender(*parse_target(args.vmc))
    if camera is not None:
        camera.close()  # the child opens it for itself
    clip = _clip(args)
    options = LiveOptions(tracker=_tracker_options(args, config, out), vmc=args.vmc,
                          body=args.body, body_clip=None if clip is None else str(clip))
    source = TrackerProcess(spec, options)
    body = inputs.body(args)
    shown = _under(args, source, body)  # a bad --body-clip is one line here, not in the child
    source.start()  # its start-up (a fresh interpreter, torch) beside the window's
    try:
        player = play_window(shown, body, report=args.verbose,
                             screenshot=args.screenshot, screenshot_frame=60,
                             quit_after=args.quit_after, view=args.view,
                             size=args.window_size)
    finally:
        source.close()
    results = source.results
    sent = f", {results.vmc_sent} VMC frames sent" if args.vmc is not None else ""
    failure = OutputError(results.vmc_error) if results.vmc_error else None
    return _finish(args, source, f"{player.quit_reason}; {source.pushed} head poses tracked, "
                   f"{player.clock.ticks} frames drawn{sent}", failure, out)


def _finish(args: argparse.Namespace, source, quit_line: str,
            failure: BaseException | None, out: Path | None) -> int:
    """What a live run prints at its end: why it stopped, the method, the tracking report."""
    if not args.quiet:
        print(f"quit: {quit_line}")
        if source.choice is not None:
            print(source.choice.line())
        if args.verbose:
            print("status: " + " | ".join(source.statuses))
    if source.report is not None:
        _print_report(source.report, args)
    elif not args.quiet and not source.error:
        print("stopped while reading the reference frames, before tracking began: nothing "
              "tracked, nothing written")
    if failure is not None:
        raise failure
    if source.error:
        report = source.report
        if report is not None and source.error == report.problem():  # as a file run says it
            raise SnhcError(_failure(report, out))
        raise SnhcError(source.error)
    return 0


def _clip(args: argparse.Namespace) -> Path | None:
    """The --body-clip (the built-in idle by default), None for none."""
    clip = args.body_clip
    if clip is not None and clip.lower() == "none":
        return None
    return IDLE_BAP if clip is None else Path(clip)


def _under(args: argparse.Namespace, head, body):
    """The live head over the --body-clip, or alone."""
    clip = _clip(args)
    if clip is None:
        return head
    from snhc.engine.mixer import layered
    from snhc.engine.sources import open_source
    from snhc.tools.commands import inputs

    base = open_source(clip, body=body)
    inputs.report(base.diagnostics, args)
    return layered(base, head, name=head.name)


def _print_report(report, args: argparse.Namespace) -> None:
    if args.quiet:
        return
    print(report.summary())
    if report.first_found is not None:
        print(f"{report.subject} first found at frame {report.first_found}")
    if args.verbose:
        print(f"held per measure: {report.measures()}")
    for path in report.written:
        if path.suffix == ".bap":
            print(f"wrote {printable(str(path))} ({report.tracked} frames at {report.fps:g} fps)")
        else:
            print(f"wrote {printable(str(path))}")
    if args.verbose and report.stage_ms:
        cost = ", ".join(f"{k} {v:.3f}" for k, v in report.stage_ms.items())
        print(f"ms per frame: {cost}")
