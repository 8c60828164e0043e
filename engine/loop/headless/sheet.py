"""The contact sheet: up to 12 evenly spaced frames of a render, half size, labelled."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from snhc.content.errors import OutputError, SnhcError
from snhc.content.outputs import cannot_write, check_file, check_suffix

SHEET_FRAMES = 12
SHEET_COLUMNS = 4


def sheet_frames(frames: range, count: int = SHEET_FRAMES) -> list[int]:
    """Up to `count` evenly spaced frames, first and last included."""
    n = min(count, len(frames))
    return sorted({frames[int(round(i))] for i in np.linspace(0, len(frames) - 1, n)})


def check_sheet(path: Path) -> None:
    """Raise OutputError unless the contact sheet can be written as the PNG file `path`."""
    try:
        check_suffix(path, (".png",), "the contact sheet")
    except OutputError:
        raise OutputError(f"--contact-sheet {path}: the contact sheet is a .png file") from None
    check_file(path)


def write_contact_sheet(thumbs: list[tuple[int, np.ndarray]], path: Path,
                        columns: int = SHEET_COLUMNS) -> Path:
    """A grid of half-size frames, each labelled with its frame number."""
    from PIL import Image, ImageDraw

    if not thumbs:
        raise SnhcError("no frames for the contact sheet")
    h, w = thumbs[0][1].shape[:2]
    tw, th = max(w // 2, 1), max(h // 2, 1)
    columns = min(columns, len(thumbs))
    rows = -(-len(thumbs) // columns)
    sheet = Image.new("RGB", (columns * tw, rows * th), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    for i, (k, rgb) in enumerate(thumbs):
        x, y = (i % columns) * tw, (i // columns) * th
        sheet.paste(Image.fromarray(rgb).resize((tw, th), Image.Resampling.BILINEAR), (x, y))
        draw.text((x + 4, y + 4), f"frame {k}", fill=(0, 0, 0))
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        sheet.save(path, format="PNG")
    except OSError as exc:
        raise cannot_write(path, exc) from None
    return path
