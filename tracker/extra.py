"""Whether the `tracker` extra (torch, OpenCV, dlib) is installed, and one line saying how to
install it when it is not: every command that needs the tracker asks here first, so a
player-only install answers `snhc track` with that line, never a ModuleNotFoundError.

Asked through `importlib.util.find_spec`, which imports nothing (torch's import alone takes
seconds).
"""

from __future__ import annotations

import importlib.util

from snhc.content.errors import SnhcError

# module -> the package of the extra that provides it (pyproject.toml, [tracker])
NEEDED = {"torch": "torch", "cv2": "opencv-python-headless"}
INSTALL = ("install it with `bash tools/setup.sh live` in the snhc checkout, or "
           "`pip install 'snhc[tracker]'`")


class MissingExtra(SnhcError):
    """The tracker extra is not installed (the message says how to install it)."""


def missing() -> list[str]:
    """The packages of the tracker extra that are not installed (importing nothing)."""
    return [package for module, package in NEEDED.items()
            if importlib.util.find_spec(module) is None]


def require(what: str) -> None:
    """Raise MissingExtra, one line naming `what` needed it and how to install it, unless
    the tracker's packages are there."""
    absent = missing()
    if absent:
        raise MissingExtra(f"{what} needs the tracker extra, which is not installed (no "
                           f"{', '.join(absent)}); {INSTALL}")
