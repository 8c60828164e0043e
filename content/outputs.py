"""Every file snhc writes for a user: one set of checks, one staging scheme.

Renders (`engine.video`), exports (glTF, BVH, `.bap`), the tracker's outputs and content packs
all go through here, so they refuse the same mistakes in the same words and lose nothing:

* **Checked first.** `check_file` / `check_folder` / `check_distinct` raise `OutputError` (one
  line) before any work for an output that cannot or must not be written: a folder where a
  file is meant (or a file where a folder is), a device or FIFO (`/dev/full`), a symbolic link
  (never written through: it may point at anyone's file), the input itself under its own name,
  a link or another path, a path under a regular file, a folder that cannot be written, a
  read-only file (by its mode bits too, so that root leaves it alone), the same file given
  twice, and a name whose suffix is not the format's
  (`check_suffix`: the suffix decides the format, or the call is refused).
* **Staged, then renamed.** New content goes to a hidden temporary in the target's own folder,
  `.STEM.RANDOM.partial.SUFFIX` (a folder: `.NAME.RANDOM.partial/`), made with an ordinary new
  file's permissions, and is renamed over the target only when complete (`Staged.commit`, an
  atomic rename within one folder). An error, a full disk (ENOSPC, EFBIG) or Ctrl-C removes the
  temporary (`Staged.discard`): an existing target stays as it was and no truncated file is
  left under the target's name. `Staged.keep` moves an interrupted run's (complete, shorter)
  file to the first free `STEM.partial.SUFFIX`, `STEM.partial-2.SUFFIX`, ... beside the target,
  never over a file: the tracker keeps what it tracked before Ctrl-C that way.

    with staged_files("out/walk.bvh") as (tmp,):
        tmp.write_text(text)               # renamed onto out/walk.bvh when the block ends well

`StagedWriter` is the base of the streaming writers (frames, `.bap` frames, table rows):
`close()` finishes and commits, `abort()` discards, `finish()` only closes the file and leaves
the decision to the owner (`staged.commit()`, `keep()` or `discard()`).
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from types import TracebackType

from snhc.content.errors import OutputError

PathLike = str | os.PathLike[str]
PARTIAL = ".partial"  # in every temporary's name, and in a kept partial's


# -- checks ------------------------------------------------------------------------------------
def check_suffix(path: PathLike, suffixes: Sequence[str], what: str) -> str:
    """The suffix of `path` (lower case) if it is one of `suffixes`, else OutputError:
    `x.glb: a BVH file ends with .bvh`."""
    suffix = Path(path).suffix.lower()
    if suffix not in suffixes:
        raise OutputError(f"{path}: {what} ends with {_either(suffixes)}")
    return suffix


def check_file(path: PathLike, *, inputs: Sequence[PathLike] = (),
               suffixes: Sequence[str] = (), what: str = "the output") -> Path:
    """Refuse (OutputError) a file output that cannot or must not be written; returns it."""
    path = Path(path)
    _not_an_input(path, inputs)
    if os.path.lexists(path):
        if path.is_dir():
            raise OutputError(f"{path}: is a folder; give a file name")
        if not path.is_file():  # /dev/full, a FIFO, a dangling link: never renamed over
            raise OutputError(f"{path}: is not a regular file (a device?); give a file name")
        if path.is_symlink():
            raise OutputError(f"{path}: is a symbolic link to {os.readlink(path)}; not written "
                              "through: give the file itself or a new name")
        if not _writable(path):
            raise OutputError(f"{path}: is read-only")
    _writable_folder(path, path.parent)
    if suffixes:
        check_suffix(path, suffixes, what)
    return path


def check_folder(path: PathLike, *, inputs: Sequence[PathLike] = ()) -> Path:
    """Refuse (OutputError) a folder output (PNG frames, a content pack) that cannot be made or
    written into; returns it."""
    path = Path(path)
    _not_an_input(path, inputs)
    if os.path.lexists(path) and not path.is_dir():
        raise OutputError(f"{path}: exists and is not a folder")
    _writable_folder(path, path)
    return path


def check_distinct(outputs: Sequence[PathLike]) -> None:
    """Refuse the same file given twice as an output of one run (under any of its names)."""
    seen: set[Path] = set()
    for out in outputs:
        real = Path(os.path.realpath(out))
        if real in seen:
            raise OutputError(f"{out}: given twice as an output")
        seen.add(real)


def _not_an_input(path: Path, inputs: Sequence[PathLike]) -> None:
    for src in inputs:
        if os.path.realpath(path) == os.path.realpath(src):
            raise OutputError(f"{path}: is the input; writing it would destroy it")
        with contextlib.suppress(OSError):
            if os.path.samefile(path, src):  # a hard link
                raise OutputError(f"{path}: is the input {src} under another name (a hard "
                                  "link); give another name")


def _writable_folder(path: Path, folder: Path) -> None:
    """The nearest existing folder at or above `folder` must be a folder we can write in."""
    existing = next(p for p in [folder, *folder.parents] if os.path.lexists(p))
    if not existing.is_dir():
        raise OutputError(f"{path}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: cannot write in {existing} (permission denied)")
    if not _writable(existing):
        raise OutputError(f"{path}: cannot write in {existing} (read-only)")


def _writable(path: Path) -> bool:
    """Writable by access(2) and by its mode bits: root passes access(2) for any file, and a
    file or folder whose modes say no one writes it (the shared data: 0444 in 0555) is meant
    to stay as it is."""
    return os.access(path, os.W_OK) and bool(path.stat().st_mode & 0o222)


def _either(suffixes: Sequence[str]) -> str:
    return suffixes[0] if len(suffixes) == 1 else \
        f"{', '.join(suffixes[:-1])} or {suffixes[-1]}"


def cannot_write(path: PathLike, exc: OSError) -> OutputError:
    """The one words for a write that failed: `out.bvh: cannot write: No space left on device`."""
    return OutputError(f"{path}: cannot write: {exc.strerror or exc}")


# -- staging -----------------------------------------------------------------------------------
class Staged:
    """One output under way: written at `tmp` (hidden, beside `final`), renamed over `final` by
    `commit()`. `folder=True` stages a folder (PNG frames): committed by a rename when `final`
    is new, else by moving each file into it."""

    def __init__(self, final: PathLike, *, folder: bool = False) -> None:
        self.final = Path(final)
        self.folder = folder
        home = self.final.parent
        name = self.final.name or "output"
        try:
            home.mkdir(parents=True, exist_ok=True)
            if folder:
                self.tmp = Path(tempfile.mkdtemp(dir=home, prefix=f".{name}.",
                                                 suffix=PARTIAL))
                os.chmod(self.tmp, 0o777 & ~_umask())
            else:
                fd, tmp = tempfile.mkstemp(dir=home, prefix=f".{self.final.stem}.",
                                           suffix=f"{PARTIAL}{self.final.suffix}")
                os.close(fd)
                self.tmp = Path(tmp)
                os.chmod(self.tmp, 0o666 & ~_umask())  # an ordinary new file, not mkstemp's 0600
        except OSError as exc:
            raise cannot_write(self.final, exc) from None

    def commit(self) -> Path:
        """Put the finished output in place (OutputError if that fails: the temporary stays
        for the caller to discard or keep)."""
        try:
            if self.folder and self.final.is_dir():
                for item in sorted(self.tmp.iterdir()):
                    os.replace(item, self.final / item.name)
                self.tmp.rmdir()
            else:
                os.replace(self.tmp, self.final)
        except OSError as exc:
            raise cannot_write(self.final, exc) from None
        return self.final

    def discard(self) -> None:
        """Drop the temporary: `final` stays as it was."""
        if self.folder and self.tmp.is_dir() and not self.tmp.is_symlink():
            shutil.rmtree(self.tmp, ignore_errors=True)
        else:
            self.tmp.unlink(missing_ok=True)

    def keep(self) -> Path:
        """An interrupted run's output, moved to the first free `STEM.partial[-N].SUFFIX` beside
        `final` (never over an existing file); returns where it is."""
        stem, suffix = ((self.final.name, "") if self.folder
                        else (self.final.stem, self.final.suffix))
        for n in range(1, 10_000):
            name = f"{stem}{PARTIAL}{'' if n == 1 else f'-{n}'}{suffix}"
            kept = self.final.with_name(name)
            if os.path.lexists(kept):
                continue
            try:
                if self.folder:
                    os.rename(self.tmp, kept)  # a new name: nothing is replaced
                else:
                    os.link(self.tmp, kept)  # fails if the name was taken meanwhile
                    self.tmp.unlink()
            except FileExistsError:
                continue
            except OSError:  # a file system without hard links: the temporary stays
                return self.tmp
            return kept
        return self.tmp


@contextlib.contextmanager
def staged_files(*finals: PathLike) -> Iterator[tuple[Path, ...]]:
    """Temporaries for `finals`, committed in the order given when the block ends without an
    exception (write a sidecar first, so the file that names it never appears without it);
    any exception removes them all, an OSError becoming one OutputError line."""
    staged: list[Staged] = []
    try:
        for final in finals:
            staged.append(Staged(final))
        yield tuple(s.tmp for s in staged)
    except BaseException as exc:
        for s in staged:
            s.discard()
        if isinstance(exc, OSError):
            raise cannot_write(staged[-1].final if staged else finals[0], exc) from None
        raise
    for i, s in enumerate(staged):
        try:
            s.commit()
        except OutputError:
            for rest in staged[i:]:
                rest.discard()
            raise


class StagedWriter:
    """Base of the streaming writers: everything goes to `staged.tmp`; `close()` finishes the
    file and renames it onto `path`, `abort()` drops it, `finish()` only closes it (the owner
    then calls `staged.commit()`, `keep()` or `discard()`). `with` closes on success and
    aborts on an exception."""

    def __init__(self, path: PathLike, *, folder: bool = False) -> None:
        self.path = Path(path)
        self.staged = Staged(self.path, folder=folder)
        self._finished = False

    @property
    def temporary(self) -> Path:
        return self.staged.tmp

    def finish(self) -> None:
        """Flush and close the temporary (once); an OSError becomes OutputError."""
        if self._finished:
            return
        self._finished = True
        try:
            self._finish()
        except OSError as exc:
            raise cannot_write(self.path, exc) from None

    def close(self) -> Path:
        """Finish and put the output in place; returns `path`."""
        try:
            self.finish()
            return self.staged.commit()
        except BaseException:
            self.staged.discard()
            raise

    def abort(self) -> None:
        """Drop what was written: `path` is left as it was."""
        try:
            self.finish()
        except Exception:  # noqa: BLE001 - already failing; the temporary goes regardless
            pass
        self.staged.discard()

    def _finish(self) -> None:
        """Close the temporary (called once, by finish)."""

    def __enter__(self) -> StagedWriter:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if kind is None:
            self.close()
        else:
            self.abort()


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask
