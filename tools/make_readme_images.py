"""Render the README's pictures of the player, headless (EGL), into docs/images/.

    .venv/bin/python -m snhc.tools.make_readme_images [--out docs/images] [--third-party out/readme]

Into --out (committed: only the project's own avatar and its own demo animation):

* `demo-sheet.png`: a contact sheet of content/default/demo.bap on the built-in avatar;
* `player.png`: one frame of it as `snhc play` draws it, status line included: the same
  `Player` loop, driven by a simulated 60 Hz display clock so that the picture is the same on
  every run;
* `lineup.png`: three avatars playing the demo from 0, 0.8 and 1.6 s (`--with demo.bap@0.8`);
* `crowd-sheet.png`: four frames of `snhc render demo.bap --crowd 100 --camera three-quarter`
  (each character from its own point of the clip, at its level of detail), half size.

Into --third-party (never committed: renders of third-party data, ../shared/data): EPFL's
applause.bap on Nancy, a contact sheet and one frame; the tool prints where it wrote them.
Every frame is rendered in the deterministic mode with 4x multisampling.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
DEMO = REPO / "content" / "default" / "demo.bap"
SHARED = Path(os.environ.get("SNHC_SHARED_DATA", REPO.parent / "shared" / "data"))
NANCY = SHARED / "vrml" / "nancy_3name3d_v1.2b.wrl"
APPLAUSE = SHARED / "bap" / "epfl_1998" / "applause.bap"
SIZE = (640, 480)
PLAYER_SECONDS = 2.6  # the demo's hand is up, mid-wave
DISPLAY_HZ = 60.0


def scene(ctx, bap: Path, body, size, camera: str, starts=(0.0,)):
    """An engine with a multisampled renderer and one character per start time."""
    from snhc.engine.engine import Engine
    from snhc.engine.render.renderer import Renderer
    from snhc.engine.sources.bapfile import BapFileSource

    source = BapFileSource(bap)
    engine = Engine(Renderer(ctx, size, samples=4))
    engine.add_lineup(body, [(source, start) for start in starts])
    engine.frame_camera(camera, aspect=size[0] / size[1])
    return engine, source


def crowd_sheet(ctx, body, size, path: Path, count: int = 100) -> Path:
    """Four evenly spaced frames of a crowd of `count` playing the demo, half size, 2 x 2."""
    from snhc.engine.crowd import add_crowd, frame_crowd
    from snhc.engine.engine import Engine
    from snhc.engine.loop.headless.sheet import sheet_frames, write_contact_sheet
    from snhc.engine.render.renderer import Renderer
    from snhc.engine.sources.bapfile import BapFileSource

    engine = Engine(Renderer(ctx, size, samples=4))
    add_crowd(engine, body, [(BapFileSource(DEMO), 0.0)], count)
    frame_crowd(engine, "three-quarter", aspect=size[0] / size[1])
    frames = sheet_frames(range(engine.frames or 1), count=4)
    written = write_contact_sheet([(k, engine.render_frame(k)) for k in frames], path, columns=2)
    release(engine)
    from PIL import Image

    with Image.open(written) as sheet:  # 256 colours: a third of the bytes, no visible change
        small = sheet.quantize(256)
    small.save(written, optimize=True)
    return written


def release(engine) -> None:
    if engine.renderer is not None:
        engine.renderer.release()


def contact_sheet(engine, path: Path) -> Path:
    from snhc.engine.loop.headless.sheet import sheet_frames, write_contact_sheet

    frames = sheet_frames(range(engine.frames))
    return write_contact_sheet([(k, engine.render_frame(k)) for k in frames], path)


def player_frame(engine, name: str, seconds: float) -> np.ndarray:
    """The frame `Player` draws `seconds` into playback on a steady simulated display (the
    clock ticks every display period; only the last two periods are drawn, which is all the
    status line's fps needs)."""
    from snhc.engine.clock import ManualTime
    from snhc.engine.player import Player

    wall = ManualTime()
    clock = engine.make_clock(display_fps=DISPLAY_HZ, now=wall)
    player = Player(engine, clock, name, now=wall)
    periods = int(round(seconds * DISPLAY_HZ))
    for _ in range(periods - 1):
        clock.tick()
        wall.advance(1 / DISPLAY_HZ)
    player.frame()
    wall.advance(1 / DISPLAY_HZ)
    engine.renderer.draw_text(player.frame(), (8, 8))
    return engine.renderer.read_rgb()


def save(rgb: np.ndarray, path: Path) -> Path:
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(rgb).save(path, optimize=True)
    return path


def render_all(ctx, size: tuple[int, int], out: Path, third_party: Path) -> Iterator[str]:
    """Render every picture; yields what it wrote (a third-party render says so)."""
    from snhc.content.load import load_body

    avatar = load_body(None)
    engine, _ = scene(ctx, DEMO, avatar, size, "front")
    yield str(contact_sheet(engine, out / "demo-sheet.png"))
    release(engine)

    engine, source = scene(ctx, DEMO, avatar, size, "three-quarter")
    yield str(save(player_frame(engine, source.name, PLAYER_SECONDS), out / "player.png"))
    release(engine)

    engine, _ = scene(ctx, DEMO, avatar, size, "front", starts=(0.0, 0.8, 1.6))
    yield str(save(engine.render_frame(int(round(3.0 * engine.fps))), out / "lineup.png"))
    release(engine)

    yield str(crowd_sheet(ctx, avatar, size, out / "crowd-sheet.png"))

    if not (NANCY.is_file() and APPLAUSE.is_file()):
        print(f"skipped Nancy: {NANCY} or {APPLAUSE} is missing", file=sys.stderr)
        return
    engine, _ = scene(ctx, APPLAUSE, load_body(NANCY), size, "three-quarter")
    note = " (third-party data: not for git)"
    yield f"{contact_sheet(engine, third_party / 'applause-nancy-sheet.png')}{note}"
    yield f"{save(engine.render_frame(20), third_party / 'applause-nancy.png')}{note}"
    release(engine)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=str(__doc__).splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "images",
                        help="folder for the project's own pictures (default docs/images)")
    parser.add_argument("--third-party", type=Path, default=REPO / "out" / "readme",
                        help="folder for renders of third-party data, kept out of git "
                             "(default out/readme)")
    parser.add_argument("--size", default=f"{SIZE[0]}x{SIZE[1]}",
                        help="WIDTHxHEIGHT of one frame (default %(default)s)")
    args = parser.parse_args(argv)
    from snhc.content.errors import SnhcError
    from snhc.engine.render.context import headless_context
    from snhc.tools.commands.options import parse_size

    try:
        size = parse_size(args.size)
    except argparse.ArgumentTypeError as exc:
        parser.error(str(exc))
    try:
        ctx = headless_context(size)
        for path in render_all(ctx, size, args.out, args.third_party):
            print(f"wrote {path}")
    except SnhcError as exc:
        print(f"make_readme_images: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
