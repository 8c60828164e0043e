"""Frame writers: H.264 .mp4, animated .gif, a folder of PNG frames; and a progress line.

The one video writer of the project: `snhc render`, `snhc demo`, `snhc.render()` and the
tracker's debug video all write through `open_writer`:

    writer = open_writer("out/clip.mp4", fps=30, size=(640, 480))   # or .gif, or "out/frames/"
    for rgb in frames:            # (H, W, 3) uint8
        writer.write(rgb)         # a PNG folder names it frame_NNNNN.png (write(rgb, frame=k))
    writer.close()                # -> the final path

`open_writer` checks the path first (a folder where a file is meant, a path under a regular file,
a device such as /dev/full, a folder it cannot write in, a frame rate the format cannot store) and
raises `OutputError` with one clear line (the project's one set of output checks,
`snhc.content.outputs`). Frames go to a hidden temporary file (or folder) beside the output,
`.NAME.RANDOM.partial.mp4`, renamed onto it by `close()` (the one staging scheme): an
interrupted or failed run never leaves a finished-looking partial video, and an existing output
stays as it was until the new one is complete. `abort()` (or leaving a `with open_writer(...)`
block by an exception) removes the temporary. Frames are streamed to disk as they come; none is
held in memory.
"""

from __future__ import annotations

import io
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from fractions import Fraction
from pathlib import Path
from typing import IO

import numpy as np

from snhc.content.errors import OutputError
from snhc.content.outputs import StagedWriter, cannot_write, check_file, check_folder
from snhc.content.printable import printable

KINDS = ("mp4", "gif", "png")
MP4_FPS = (0.001, 480.0)  # what ffmpeg's rate and the mp4 time base store faithfully
GIF_MAX_DELAY = 65535  # centiseconds: a GIF frame's delay is a 16-bit count of 1/100 s
GIF_MAX_FPS = 50.0  # 2/100 s a frame: browsers and viewers show shorter delays as 1/10 s


def output_kind(path: str | Path) -> str:
    """'png' (a folder: a trailing slash, or an existing folder not named .mp4/.gif), 'mp4' or
    'gif'."""
    text = str(path)
    if text.endswith(("/", "\\")):
        return "png"
    suffix = Path(text).suffix.lower()
    if suffix in (".mp4", ".gif"):
        return suffix[1:]  # a file is meant, even if a folder has that name (check_output)
    if Path(text).is_dir():
        return "png"
    raise OutputError(f"{text}: give a .mp4, a .gif or a folder (ending with /) as the output")


def check_output(path: Path, kind: str, inputs: Sequence[Path] = ()) -> None:
    """Raise OutputError if `path` cannot take an output of `kind` (nothing is written): the
    project's one set of output checks (`snhc.content.outputs`)."""
    if kind == "png":
        check_folder(path, inputs=inputs)
    else:
        check_file(path, inputs=inputs)


def check_fps(kind: str, fps: float) -> None:
    """Raise OutputError if a `kind` output cannot store frames at `fps`."""
    import math

    if not (math.isfinite(fps) and fps > 0):
        raise OutputError(f"frame rate {fps:g} is not a positive number")
    if kind == "mp4" and not MP4_FPS[0] <= fps <= MP4_FPS[1]:
        raise OutputError(f"an .mp4 stores {MP4_FPS[0]:g} to {MP4_FPS[1]:g} fps, not {fps:g}; "
                          "render PNG frames instead")
    if kind == "gif" and fps > GIF_MAX_FPS:
        raise OutputError(f"a GIF plays at most {GIF_MAX_FPS:g} fps (players show frames of "
                          f"under 2/100 s for 1/10 s), not {fps:g}; render to .mp4 instead")
    if kind == "gif" and 100.0 / fps > GIF_MAX_DELAY:
        raise OutputError(f"a GIF frame lasts at most {GIF_MAX_DELAY / 100:g} s, and {fps:g} fps "
                          f"asks for {1 / fps:g} s; render to .mp4 or PNG frames instead")


def check_size(kind: str, size: tuple[int, int]) -> None:
    """Raise OutputError if a `kind` output cannot store frames of `size` (width, height)."""
    if kind == "mp4" and (size[0] % 2 or size[1] % 2):  # yuv420p: colour at half resolution
        raise OutputError(f"an .mp4 needs an even width and height, not {size[0]}x{size[1]}")


def open_writer(path: str | Path, fps: float, size: tuple[int, int],
                kind: str | None = None, first: int = 0) -> FrameWriter:
    """A checked writer for `path` (.mp4, .gif, or a folder ending with / for PNG frames) of
    `size` (width, height) frames at `fps`. PNG frames are numbered from `first` unless each
    `write` gives its own number."""
    kind = kind or output_kind(path)  # before Path(): it drops the trailing / of a folder
    path = Path(path)
    check_output(path, kind)
    check_fps(kind, fps)
    check_size(kind, size)
    writer = {"mp4": Mp4Writer, "gif": GifWriter, "png": PngWriter}[kind]
    try:
        return writer(path, fps, size, first)
    except OSError as exc:
        raise cannot_write(path, exc) from None


class FrameWriter(StagedWriter):
    """Base of the writers: frames to a staged temporary (`snhc.content.outputs`), renamed
    onto `path` by `close()`; `abort()` drops it, `finish()` only closes it."""

    kind = ""
    folder = False

    def __init__(self, path: Path, fps: float, size: tuple[int, int], first: int = 0) -> None:
        self.fps, self.size = float(fps), size
        self.frames = 0  # written so far
        self.next_number = first
        super().__init__(path, folder=self.folder)
        try:
            self._open()
        except BaseException:  # Ctrl-C or a failure while starting: no temporary stays
            self.staged.discard()
            raise

    def _open(self) -> None:
        """Start writing the temporary (after it was made)."""

    def write(self, rgb: np.ndarray, frame: int | None = None) -> None:
        """Append one (H, W, 3) uint8 frame; `frame` is its number (PNG names only)."""
        h, w = rgb.shape[:2]
        if (w, h) != tuple(self.size):
            raise OutputError(f"{self.path}: frame of {w}x{h}, not {self.size[0]}x{self.size[1]}")
        number = self.next_number if frame is None else frame
        try:
            self._write(np.ascontiguousarray(rgb, dtype=np.uint8), number)
        except OSError as exc:
            self.abort()
            raise cannot_write(self.path, exc) from None
        self.frames += 1
        self.next_number = number + 1

    def _write(self, rgb: np.ndarray, number: int) -> None:
        raise NotImplementedError


class Mp4Writer(FrameWriter):
    """H.264 (yuv420p, crf 10) through the ffmpeg binary imageio-ffmpeg bundles (no system
    ffmpeg), fed raw RGB on a pipe. ffmpeg runs in its own process group (Ctrl-C reaches us,
    not it) and its exit status is checked: a full disk is an error, not a short video."""

    kind = "mp4"
    _ffmpeg: subprocess.Popen | None = None

    def _open(self) -> None:
        import imageio_ffmpeg

        w, h = self.size
        rate = str(Fraction(self.fps).limit_denominator())
        self._log = tempfile.TemporaryFile()
        self._ffmpeg = subprocess.Popen(
            [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-v", "error", "-f", "rawvideo",
             "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", rate, "-i", "-", "-an",
             "-vcodec", "libx264", "-pix_fmt", "yuv420p", "-crf", "10", "-f", "mp4",
             str(self.temporary)],
            stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=self._log,
            start_new_session=True)

    def _write(self, rgb: np.ndarray, number: int) -> None:
        assert self._ffmpeg is not None and self._ffmpeg.stdin is not None
        try:
            self._ffmpeg.stdin.write(rgb.tobytes())
        except BrokenPipeError:  # ffmpeg stopped: its own words say why
            self._ffmpeg.wait()
            raise OSError(self._ffmpeg_error()) from None

    def _finish(self) -> None:
        ffmpeg, self._ffmpeg = self._ffmpeg, None
        if ffmpeg is None:
            return
        try:
            assert ffmpeg.stdin is not None
            ffmpeg.stdin.close()
        except BrokenPipeError:
            pass
        try:
            if ffmpeg.wait() != 0:
                raise OSError(self._ffmpeg_error())
        finally:
            self._log.close()

    def abort(self) -> None:
        if self._ffmpeg is not None:  # nothing to finish: stop ffmpeg now
            self._ffmpeg.kill()
        super().abort()

    def _ffmpeg_error(self) -> str:
        self._log.seek(0)
        lines = self._log.read().decode("utf-8", "replace").strip().splitlines()
        return f"ffmpeg failed: {lines[-1].split('] ')[-1]}" if lines else "ffmpeg failed"


class GifWriter(FrameWriter):
    """An animated, looping GIF written frame by frame, each frame with its own 256-colour
    palette and its own full image (nothing merged or cropped).

    Timing is exact over the clip: GIF delays are whole 1/100 s, so frame i lasts
    round((i + 1) * 100 / fps) - round(i * 100 / fps) centiseconds (30 fps: 3, 3, 4, 3, 3, 4,
    ...), and frame i starts at i / fps to the nearest 1/100 s. Pillow encodes each frame;
    the file is assembled here, so no frame waits in memory for the next."""

    kind = "gif"

    _file: IO[bytes] | None = None

    def _open(self) -> None:
        self._file = open(self.temporary, "wb")  # noqa: SIM115 - closed in _finish
        w, h = self.size
        # GIF89a, logical screen w x h with no global colour table, then loop forever
        self._file.write(b"GIF89a" + w.to_bytes(2, "little") + h.to_bytes(2, "little")
                         + b"\x00\x00\x00"
                         + b"\x21\xff\x0bNETSCAPE2.0\x03\x01\x00\x00\x00")

    def delay(self, i: int) -> int:
        """Centiseconds frame i is shown."""
        return round((i + 1) * 100 / self.fps) - round(i * 100 / self.fps)

    def _write(self, rgb: np.ndarray, number: int) -> None:
        from PIL import Image

        assert self._file is not None
        # fast octree: a tenth of median cut's time (3 against 30 ms at 640x480) for a mean
        # error of 1/255 a channel on our renders
        frame = Image.fromarray(rgb).quantize(colors=256, method=Image.Quantize.FASTOCTREE,
                                              dither=Image.Dither.NONE)
        buf = io.BytesIO()
        frame.save(buf, format="GIF", optimize=False)
        table, image = split_gif(buf.getvalue())
        delay = self.delay(self.frames).to_bytes(2, "little")
        # graphic control: disposal 1 (leave the frame in place; the next covers it whole)
        self._file.write(b"\x21\xf9\x04\x04" + delay + b"\x00\x00")
        self._file.write(image[:9] + bytes([image[9] | 0x80 | table[0]]) + table[1]
                         + image[10:])

    def _finish(self) -> None:
        if self._file is not None:
            file, self._file = self._file, None
            with file:
                file.write(b"\x3b")  # trailer


def split_gif(data: bytes) -> tuple[tuple[int, bytes], bytes]:
    """A one-frame GIF from pillow -> ((table size bits, global colour table), the image:
    descriptor and LZW data). The table becomes the frame's local colour table."""
    packed = data[10]
    if not packed & 0x80:
        raise ValueError("pillow wrote a GIF without a colour table")
    bits = packed & 0x07
    pos = 13 + 3 * (2 << bits)
    table = data[13:pos]
    while data[pos] == 0x21:  # skip extensions: label, then sub-blocks until a 0 length
        pos += 2
        while data[pos]:
            pos += data[pos] + 1
        pos += 1
    if data[pos] != 0x2C or data[pos + 9] & 0x80:
        raise ValueError("unexpected GIF layout from pillow")
    end = len(data) - 1 if data[-1] == 0x3B else len(data)  # without the trailer
    return (bits, table), data[pos:end]


class PngWriter(FrameWriter):
    """frame_NNNNN.png per frame (NNNNN: the frame's number), in a hidden folder moved into
    place by close()."""

    kind = "png"

    folder = True

    def _write(self, rgb: np.ndarray, number: int) -> None:
        from PIL import Image

        Image.fromarray(rgb).save(self.temporary / frame_name(number))


def frame_name(number: int) -> str:
    return f"frame_{number:05d}.png"


class Progress:
    """Progress of a long job on stderr through tqdm (count, rate, ETA) while stderr is a
    terminal; elsewhere only one final line. `quiet` silences both."""

    def __init__(self, total: int, label: str = "", unit: str = "frame", quiet: bool = False,
                 stream: IO[str] | None = None) -> None:
        from tqdm import tqdm

        self.stream = stream if stream is not None else sys.stderr
        label = printable(label)  # a file name may hold terminal escapes
        self.label, self.unit, self.total, self.quiet = label, unit, total, quiet
        self.done = 0
        self._start = time.perf_counter()
        tty = bool(getattr(self.stream, "isatty", lambda: False)())
        # a terminal that reports no size (0x0, as a bare pty does) gets no bar at all from
        # tqdm: give it 80x24 then
        size = shutil.get_terminal_size((80, 24))
        self._bar = tqdm(total=total, desc=label, unit=unit, file=self.stream,
                         disable=quiet or not tty, ncols=size.columns or 80,
                         nrows=size.lines or 24)

    def update(self, n: int = 1) -> None:
        self.done += n
        self._bar.update(n)

    def close(self) -> None:
        """End the bar; off a terminal, print the one final line."""
        disabled = self._bar.disable
        self._bar.close()
        if disabled and not self.quiet:
            seconds = time.perf_counter() - self._start
            rate = self.done / seconds if seconds > 0 else float("inf")
            print(f"{self.label}: {self.done}/{self.total} {self.unit}s in {seconds:.1f} s "
                  f"({rate:.1f} {self.unit}s/s)", file=self.stream)
