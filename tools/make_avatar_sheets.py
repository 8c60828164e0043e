"""Render docs/avatars.md's contact sheets: EPFL's applause.bap on each shared avatar, headless
(EGL, 4x multisampling), 8 evenly spaced frames of 240x320 as half-size thumbnails.

    .venv/bin/python -m snhc.tools.make_avatar_sheets [--out docs/images]
                                                      [--third-party out/avatars]

Into --out (committed): the avatars whose licence lets a render of them be shown with credit
(CC0, CC-BY; the credit is in docs/avatars.md). Into --third-party (never committed): the
others (Michelle, under Adobe's Mixamo terms, kept for internal evaluation). The tool prints
where each went.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Iterator
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("SNHC_SHARED_DATA", REPO.parent / "shared" / "data"))
APPLAUSE = SHARED / "bap" / "epfl_1998" / "applause.bap"
SIZE = (240, 320)
FRAMES = 8
# file, sheet name, may a render be committed (its licence)
AVATARS = (
    ("Godette_vrm_v4.vrm", "avatar-godette-applause.png", True),  # CC-BY 3.0
    ("Casual.glb", "avatar-casual-applause.png", True),  # CC0
    ("kaykit_manny/manny_med_mod.gltf", "avatar-kaykit-applause.png", True),  # CC0
    ("CesiumMan.glb", "avatar-cesiumman-applause.png", True),  # CC-BY 4.0
    ("Michelle.glb", "avatar-michelle-applause.png", False),  # Mixamo terms
)


def sheet(ctx, body, path: Path) -> Path:
    from snhc.engine.engine import Engine
    from snhc.engine.loop.headless.sheet import sheet_frames, write_contact_sheet
    from snhc.engine.render.renderer import Renderer
    from snhc.engine.sources.bapfile import BapFileSource

    engine = Engine(Renderer(ctx, SIZE, samples=4))
    engine.add_lineup(body, [(BapFileSource(APPLAUSE), 0.0)])
    engine.frame_camera("front", aspect=SIZE[0] / SIZE[1])
    try:
        assert engine.frames is not None, "a clip has a length"
        frames = sheet_frames(range(engine.frames), FRAMES)
        return write_contact_sheet([(k, engine.render_frame(k)) for k in frames], path)
    finally:
        if engine.renderer is not None:
            engine.renderer.release()


def render_all(ctx, out: Path, third_party: Path) -> Iterator[str]:
    from snhc.content.gltf import load_avatar

    for name, sheet_name, shown in AVATARS:
        source = SHARED / "avatars" / name
        if not source.is_file():
            print(f"skipped {name}: {source} is missing", file=sys.stderr)
            continue
        target = (out if shown else third_party) / sheet_name
        note = "" if shown else " (its licence keeps it out of git)"
        yield f"{sheet(ctx, load_avatar(source).body, target)}{note}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=str(__doc__).splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "docs" / "images",
                        help="folder for the sheets that may be committed (default docs/images)")
    parser.add_argument("--third-party", type=Path, default=REPO / "out" / "avatars",
                        help="folder for the others, kept out of git (default out/avatars)")
    args = parser.parse_args(argv)
    from snhc.content.errors import SnhcError
    from snhc.engine.render.context import headless_context

    if not APPLAUSE.is_file():
        print(f"make_avatar_sheets: error: {APPLAUSE} is missing", file=sys.stderr)
        return 1
    try:
        ctx = headless_context(SIZE)
        for path in render_all(ctx, args.out, args.third_party):
            print(f"wrote {path}")
    except SnhcError as exc:
        print(f"make_avatar_sheets: error: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
