"""Latency of the live avatar: from a camera frame to the pose on screen and to the VMC packet.

  OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_live.py [--seconds 20] [--no-window]
      [--video ../shared/data/video/people/liveportrait_d6.mp4] [--json out/bench_live.json]

A video stands in for the camera at its real rate: a real 30 fps talking-head clip
(liveportrait_d6, 480x480) made 640x480 at 30 fps (scaled to the width, the middle cropped,
MJPG as webcams send) in a temporary folder, read by the tracker's own capture with
`realtime` (a frame arrives k / 30 s after the first; frames a busy tracker misses are dropped,
as a camera drops them). The live path is what `snhc track --device 0 --play --vmc HOST:PORT`
runs: the tracker (auto: the face method at once) and the VMC stream (its own no-surface
loop, to a receiver on 127.0.0.1) in a child process, the window (640x480, head and
shoulders, the built-in idle under the head) in this one, the poses over a pipe into its
mailbox. Each tracked frame is stamped (engine/latency.py)
at capture, measured (the tracker has its pose), mailbox (published), drawn (the window's
frame showing it issued), swapped (on screen) and vmc (its packet sent). Printed: the median
and 95th percentile of each step and of capture -> screen and capture -> VMC, the rates, the
tracker's cost per stage, and the load average (the machine is shared).

With no display it runs itself under `xvfb-run`. `--no-window` measures the VMC stream alone
(`snhc track --device 0 --vmc HOST:PORT`).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from snhc.engine.latency import STAGES  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
VIDEO = REPO.parent / "shared" / "data" / "video" / "people" / "liveportrait_d6.mp4"
SIZE, FPS = (640, 480), 30.0
STEPS = (("capture", "measured"), ("measured", "mailbox"), ("mailbox", "vmc"),
         ("capture", "vmc"), ("mailbox", "piped"), ("piped", "drawn"), ("drawn", "swapped"),
         ("capture", "swapped"))
TARGETS = {("capture", "swapped"): (33.0, 50.0), ("capture", "vmc"): (10.0, None)}
SETTLE = 1.0  # seconds after the first pose: the start-up's frames are not the steady state
STARTUP = 120.0  # seconds the run waits for the first pose before its window opens


def make_standin(src: Path, dst: Path, seconds: float) -> Path:
    """`src` as a 640x480, 30 fps MJPG video of at most `seconds` (a webcam's picture)."""
    import cv2

    cap = cv2.VideoCapture(str(src))
    out = cv2.VideoWriter(str(dst), cv2.VideoWriter_fourcc(*"MJPG"), FPS, SIZE)
    for _ in range(int(seconds * FPS)):
        ok, frame = cap.read()
        if not ok:
            break
        h, w = frame.shape[:2]
        scaled = cv2.resize(frame, (SIZE[0], round(h * SIZE[0] / w)), interpolation=cv2.INTER_AREA)
        top = (scaled.shape[0] - SIZE[1]) // 2
        out.write(np.ascontiguousarray(scaled[top:top + SIZE[1]]))
    out.release()
    cap.release()
    return dst


class Receiver:
    """A UDP socket on 127.0.0.1 counting the packets that come (the VMC receiver)."""

    def __init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.packets = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                self.sock.recv(65536)
                self.packets += 1
            except TimeoutError:
                pass

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2)
        self.sock.close()


def measure(video: Path, seconds: float, window: bool = True,
            size: tuple[int, int] = (640, 480), child: bool = True) -> dict:
    """Run the live path on `video` for about `seconds`; the stage times and the rates. With
    the window as `snhc track --play --vmc` runs it (the tracker and the VMC stream in a
    process of their own, tracker/process.py); without, as `snhc track --vmc` (one process)."""
    from snhc.content.load import load_body
    from snhc.engine.latency import LatencyLog
    from snhc.engine.mixer import layered
    from snhc.engine.sources import open_source
    from snhc.tools.commands.track import IDLE_BAP

    body = load_body(None)
    receiver = Receiver()
    target = f"127.0.0.1:{receiver.port}"
    load = [os.getloadavg()[0]]
    started = time.perf_counter()
    drawn = 0
    if window and child:
        from snhc.engine.loop.window import play_window
        from snhc.tracker.process import LiveOptions, TrackerProcess

        source = TrackerProcess(str(video), LiveOptions(tracker={}, vmc=target,
                                                        body_clip=str(IDLE_BAP), latency=True))
        source.latency = LatencyLog()
        source.start()
        source.wait_newer(0, STARTUP)  # the child's start-up is not the run's
        try:
            player = play_window(layered(open_source(IDLE_BAP), source), body, view="head",
                                 size=size, quit_after=seconds, report=False)
        finally:
            source.close()
        drawn, sent = player.clock.ticks, source.results.vmc_sent
        dropped, report = source.results.dropped, source.report
    elif window:  # the tracker and the VMC stream as threads beside the window, one process
        from snhc.engine.loop.nosurface import StreamThread
        from snhc.engine.loop.timers import LiveTimer
        from snhc.engine.loop.window import play_window
        from snhc.engine.vmc import VmcSender, VmcSystem
        from snhc.tracker.live import TrackerSource

        sys.setswitchinterval(0.0005)
        source = TrackerSource(str(video))
        source.latency = LatencyLog()
        sender = VmcSender("127.0.0.1", receiver.port)
        vmc = StreamThread(layered(open_source(IDLE_BAP), source), body,
                           systems=[VmcSystem(sender)], timer=LiveTimer(source))
        vmc.start()
        source.wait_newer(0, STARTUP)  # the tracker's start-up is not the run's
        try:
            player = play_window(layered(open_source(IDLE_BAP), source), body, view="head",
                                 size=size, quit_after=seconds, report=False)
        finally:
            vmc.close()
            source.close()
        drawn, sent, dropped = player.clock.ticks, sender.sent, source._source.dropped
        report = source.report
    else:
        from snhc.engine.loop.nosurface import StreamThread
        from snhc.engine.loop.timers import LiveTimer
        from snhc.engine.vmc import VmcSender, VmcSystem
        from snhc.tracker.live import TrackerSource

        sys.setswitchinterval(0.0005)  # as `snhc track --vmc` does
        source = TrackerSource(str(video))
        source.latency = LatencyLog()
        sender = VmcSender("127.0.0.1", receiver.port)
        vmc = StreamThread(layered(open_source(IDLE_BAP), source), body,
                           systems=[VmcSystem(sender)], timer=LiveTimer(source))
        timer = threading.Timer(seconds, vmc.stop.set)
        timer.start()
        vmc.run()
        timer.cancel()
        source.close()
        sent, dropped, report = sender.sent, source._source.dropped, source.report
    spent = time.perf_counter() - started
    load.append(os.getloadavg()[0])
    receiver.close()
    log = source.latency
    assert log is not None
    frames = log.frames()  # serial -> {stage: time}
    first = min((s["mailbox"] for s in frames.values() if "mailbox" in s), default=0.0)
    steady = {k: s for k, s in frames.items() if s.get("capture", 0.0) > first + SETTLE}
    captured = sorted(s["capture"] for s in steady.values())
    span = captured[-1] - captured[0] if len(captured) > 1 else 0.0
    return {
        "window": (f"{size[0]}x{size[1]}" + ("" if child else ", one process")) if window
        else None, "seconds": spent, "load": load,
        "spans": {f"{a}->{b}": _spans(steady, a, b) for a, b in STEPS},
        "start": _start(frames, "swapped" if window else "vmc"),
        "frames": frames,
        "stamped": {stage: sum(stage in s for s in frames.values()) for stage in STAGES},
        "steady_seconds": span,
        "steady_tracked": len(captured) / span if span else 0.0,  # poses a second
        "steady_shown": sum("swapped" in s for s in steady.values()) / span if span else 0.0,
        "tracked": source.pushed, "dropped": dropped, "drawn": drawn,
        "vmc_sent": sent, "vmc_received": receiver.packets,
        "stage_ms": report.stage_ms if report is not None else {},
        "method": source.choice.line() if source.choice is not None else "",
    }


def _start(frames: dict[int, dict[str, float]], stop: str) -> list[float]:
    """Milliseconds from the first frame's capture to the first pose at `stop` (start-up)."""
    captures = [f["capture"] for f in frames.values() if "capture" in f]
    stops = [f[stop] for f in frames.values() if stop in f]
    return [1e3 * (min(stops) - min(captures))] if captures and stops else []


def _spans(frames: dict[int, dict[str, float]], start: str, stop: str) -> list[float]:
    return [1e3 * (f[stop] - f[start]) for f in frames.values() if start in f and stop in f]


def table(result: dict) -> str:
    lines = [f"{'step':<22}{'frames':>8}{'median ms':>11}{'p95 ms':>9}  target"]
    for a, b in STEPS:
        ms = np.asarray(result["spans"][f"{a}->{b}"])
        if ms.size == 0:
            continue
        med, p95 = np.median(ms), np.percentile(ms, 95)
        target = TARGETS.get((a, b))
        said = ""
        if target is not None:
            ok = med <= target[0] and (target[1] is None or p95 <= target[1])
            limits = f"<= {target[0]:g}" + (f" / {target[1]:g}" if target[1] else "")
            said = f"{limits}: {'met' if ok else 'NOT met'}"
        lines.append(f"{a + ' -> ' + b:<22}{ms.size:>8}{med:>11.1f}{p95:>9.1f}  {said}")
    if result["start"]:
        lines.append(f"(steady state: frames captured from {SETTLE:g} s after the first pose; "
                     f"the first pose was out {result['start'][0]:.0f} ms after the first "
                     "frame: the face check and the tracker's start-up)")
    s = result["seconds"]
    lines.append(f"steady state, {result['steady_seconds']:.1f} s: the camera {FPS:g} fps, "
                 f"tracked {result['steady_tracked']:.1f} poses a second, "
                 f"{result['steady_shown']:.1f} of them a second on screen")
    lines.append(f"the whole run, {s:.1f} s (start-up included): {result['tracked']} poses "
                 f"({result['dropped']} frames dropped by the tracker's lag), {result['drawn']} "
                 f"frames drawn, {result['vmc_sent']} VMC packets sent, "
                 f"{result['vmc_received']} received")
    cost = ", ".join(f"{k} {v:.2f}" for k, v in result["stage_ms"].items())
    lines.append(f"tracker ms per frame: {cost}")
    lines.append(f"window {result['window'] or 'none'}; {result['method']}; load average "
                 f"{result['load'][0]:.1f} -> {result['load'][1]:.1f} on {os.cpu_count()} cores")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=str(__doc__).splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--video", type=Path, default=VIDEO)
    parser.add_argument("--no-window", action="store_true", help="the VMC stream alone")
    parser.add_argument("--one-process", action="store_true",
                        help="the tracker and the VMC stream as threads beside the window (for "
                             "comparison: the command runs them in a process of their own)")
    parser.add_argument("--size", default="640x480", help="the window's size (640x480: "
                        "snhc track --play's)")
    parser.add_argument("--json", type=Path, default=None, help="also write the figures here")
    args = parser.parse_args(argv)
    window = not args.no_window
    if window and not os.environ.get("DISPLAY"):
        if shutil.which("xvfb-run") is None:
            print("no display and no xvfb-run: use --no-window", file=sys.stderr)
            return 1
        return subprocess.call(["xvfb-run", "-a", "-s", "-screen 0 1024x768x24",
                                sys.executable, __file__, *(argv or sys.argv[1:])])
    if not args.video.is_file():
        print(f"{args.video}: not found (the shared data)", file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        video = make_standin(args.video, Path(tmp) / "camera.avi", args.seconds + 10)
        w, h = (int(v) for v in args.size.split("x"))
        result = measure(video, args.seconds, window=window, size=(w, h),
                         child=not args.one_process)
    print(table(result))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
