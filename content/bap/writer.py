"""Writing standard `.bap` files: 3.1 with 186-token masks, 3.2 with 296.

Values are written as the file's integers (1e-5 rad for rotations, mm for 181-183). Both
writers stage (`snhc.content.outputs`): the file appears under its name only when complete, and
an existing one stays as it was until then. `BapWriter` streams: it flushes every frame to its
temporary, so an interrupted run leaves a readable file there. Its header's
frame count is a fixed-width field that starts at 0 and is rewritten in place by `close()`;
readers never require that count to match (an interrupted file reads, with a warning).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from snhc.content.arguments import path_argument
from snhc.content.bap.clip import BapClip
from snhc.content.bap.reader import VALUE_LIMIT
from snhc.content.bap.table import NUM_BAPS, NUM_STANDARD
from snhc.content.errors import ConfigError, SnhcError
from snhc.content.outputs import StagedWriter, cannot_write, check_file, staged_files

VERSIONS = {NUM_STANDARD: "3.1", NUM_BAPS: "3.2"}
COUNT_WIDTH = 10  # room for the frame count that close() writes over the placeholder
NOTE = "# MPEG-4 BAP file written by snhc: rotations in 1e-5 rad, translations (181-183) in mm"


def _fps_text(fps: float) -> str:
    fps = float(fps)
    if not np.isfinite(fps) or fps <= 0:
        raise SnhcError(f"the frame rate must be a positive number, not {fps!r}")
    return str(int(fps)) if fps.is_integer() else repr(fps)


def sequence_name(text: str, default: str = "bap") -> str:
    """A valid sequence name made from any text (a file's stem): each run of spaces, control
    or other unprintable characters becomes one `_`, and leading `#` (a comment mark) and `_`
    go: "my walk" -> "my_walk", "#take1" -> "take1", "" -> `default`."""
    name = "".join(c if c.isprintable() and not c.isspace() else " " for c in text)
    name = "_".join(name.split()).lstrip("#_")
    return name or default


def _check_name(name: str) -> str:
    if not name or any(c.isspace() for c in name) or name.startswith("#"):
        raise SnhcError(f"a BAP sequence name must be one word without spaces, not {name!r}")
    return name


def _comment_lines(comments: tuple[str, ...]) -> str:
    """`#` lines; a newline inside a comment would start a record, so it becomes a space."""
    return "".join("# " + " ".join(c.splitlines()) + "\n" for c in comments)


def _check_nbaps(nbaps: int) -> int:
    if nbaps not in VERSIONS:
        raise SnhcError(f"a BAP file has 186 or 296 BAPs per mask, not {nbaps}")
    return nbaps


def _mask_line(mask: np.ndarray) -> bytes:
    chars = np.full(2 * len(mask), 32, dtype=np.uint8)  # "0 1 0 ... 1\n"
    chars[::2] = mask.astype(np.uint8) + 48
    chars[-1] = 10
    return chars.tobytes()


def _values_line(number: int, values: np.ndarray) -> bytes:
    return (" ".join([str(int(number)), *map(str, values.tolist())]) + "\n").encode("ascii")


def _frame_arrays(values, mask, nbaps: int) -> tuple[np.ndarray, np.ndarray]:
    """-> (mask (nbaps,) bool, the masked values as int64). Float values are rounded."""
    values = np.asarray(values)
    if values.ndim != 1 or len(values) not in (nbaps, NUM_BAPS):
        raise SnhcError(f"a frame needs {nbaps} or {NUM_BAPS} values, got shape {values.shape}")
    if mask is None:
        mask = np.ones(len(values), dtype=bool)
    mask = np.asarray(mask, dtype=bool)
    if mask.shape != values.shape:
        raise SnhcError(f"mask shape {mask.shape} does not match values shape {values.shape}")
    if mask[nbaps:].any():
        raise SnhcError(f"a {VERSIONS[nbaps]} file has {nbaps} BAPs; extension BAPs "
                        f"{np.flatnonzero(mask[nbaps:])[:5] + nbaps + 1} are masked")
    return mask[:nbaps], _checked(values[:nbaps][mask[:nbaps]])


def _checked(values: np.ndarray, what: str = "BAP value") -> np.ndarray:
    """-> int64 values that a reader accepts: whole numbers (floats are rounded) of at most 10
    digits (`reader.VALUE_LIMIT`). Compared before the cast, where a float beyond int64 (or a
    NaN) would wrap around."""
    values = np.asarray(values)
    if values.dtype.kind not in "biuf":
        raise ConfigError(f"{what}s must be numbers, not {values.dtype}")
    if values.dtype.kind == "f":
        if not np.isfinite(values).all():
            raise ConfigError(f"a {what} is {values[~np.isfinite(values)].flat[0]}: a .bap "
                              "file holds finite whole numbers")
        values = np.rint(values)
    big = (values > VALUE_LIMIT) | (values < -VALUE_LIMIT)
    if np.any(big):
        raise SnhcError(f"{what} {np.asarray(values)[big].flat[0]:.0f} has more than 10 digits: "
                        f"no .bap reader accepts it")
    return np.asarray(values).astype(np.int64)


class BapWriter(StagedWriter):
    """Write a `.bap` file frame by frame (`with BapWriter(path, "head", 25) as w: ...`).

    Frames go to a staged temporary beside `path` (`snhc.content.outputs`), flushed as they
    come, and `close()` renames it onto `path`: an existing file is replaced only by a finished
    one. `abort()` drops it; `finish()` only closes it (the tracker then commits or keeps it)."""

    def __init__(self, path: str | Path, name: str = "snhc", fps: float = 25.0,
                 nbaps: int = NUM_BAPS, *, comments: tuple[str, ...] = ()) -> None:
        self.nbaps = _check_nbaps(nbaps)
        self.frames_written = 0
        head = _comment_lines(comments) + NOTE + "\n"
        prefix = f"{VERSIONS[nbaps]} {_check_name(name)} {_fps_text(fps)} "
        check_file(path, suffixes=(".bap",), what="a BAP file")
        super().__init__(path)
        try:
            self._file = open(self.temporary, "wb")  # closed by finish()
            self._file.write((head + prefix).encode("ascii"))
            self._count_at = self._file.tell()
            self._file.write(f"{0:<{COUNT_WIDTH}d}\n".encode("ascii"))
            self._file.flush()
        except OSError as exc:
            self.abort()
            raise cannot_write(self.path, exc) from None

    def write_frame(self, number: int, values, mask=None) -> None:
        """One frame: `values` (186 or 296,) in file units; `mask` selects what is written
        (all BAPs when None). Flushed at once, so a reader can follow the temporary live and a
        killed run leaves every frame in it."""
        mask, masked = _frame_arrays(values, mask, self.nbaps)
        number = int(_checked(np.array([number]), "frame number")[0])
        self._file.write(_mask_line(mask) + _values_line(number, masked))
        self._file.flush()
        self.frames_written += 1

    def _finish(self) -> None:
        """Write the real frame count into the header and close the file."""
        with self._file:
            self._file.seek(self._count_at)
            self._file.write(f"{self.frames_written:<{COUNT_WIDTH}d}".encode("ascii"))


def write_bap(clip: BapClip, path: str | Path, *, nbaps: int | None = None,
              comments: tuple[str, ...] = ()) -> Path:
    """Write a whole clip as a standard file (3.1 for 186 BAPs, 3.2 for 296; default: the
    clip's own `nbaps`), `comments` first as `#` lines. Reading the result back gives the same
    values, masks and frame numbers. Float values are rounded; a NaN is refused (ConfigError),
    as is a path that cannot or must not be written (OutputError: `snhc.content.outputs`, a
    suffix other than .bap included). Missing folders are made; the file is staged and renamed
    over `path` only when whole."""
    if not isinstance(clip, BapClip):
        raise TypeError(f"write_bap needs a BapClip, not {type(clip).__name__}")
    path = path_argument(path, "path")
    nbaps = _check_nbaps(clip.nbaps if nbaps is None else nbaps)
    if clip.masks[:, nbaps:].any():
        raise SnhcError(f"{clip.source or 'the clip'} uses extension BAPs; write it with 296")
    masked = _checked(clip.values[:, :nbaps][clip.masks[:, :nbaps]])
    numbers = _checked(clip.frame_numbers, "frame number")
    path = check_file(path, suffixes=(".bap",), what="a BAP file")
    head = _comment_lines(comments)
    lines = [f"{head}{NOTE}\n{VERSIONS[nbaps]} {_check_name(clip.name)} {_fps_text(clip.fps)} "
             f"{clip.num_frames}\n".encode("ascii")]
    counts = clip.masks[:, :nbaps].sum(axis=1)
    starts = np.r_[0, np.cumsum(counts)]
    for k, mask in enumerate(clip.masks):
        lines.append(_mask_line(mask[:nbaps]))
        lines.append(_values_line(numbers[k], masked[starts[k]:starts[k + 1]]))
    with staged_files(path) as (tmp,):  # an existing file is replaced only by a whole one
        tmp.write_bytes(b"".join(lines))
    return path
