"""In-memory BAP animation: a file's header, a whole clip, one streamed frame."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from snhc.content.bap.table import NUM_BAPS, UNIT_SI
from snhc.content.diagnostics import Diagnostic


@dataclass(frozen=True)
class BapHeader:
    """The header line `version name fps nframes`."""

    version: str  # "3.1" (186 BAPs) or "3.2" (296) in standard files; kept as written
    name: str
    fps: float
    nframes: int  # as declared; the reader never requires it to match the frames present
    line: int = 0  # where it was found (1-based), 0 when not read from a file


@dataclass(frozen=True, eq=False)
class BapFrame:
    """One frame of a stream: `values` is the held state of all 296 BAPs after this frame."""

    index: int  # 0-based position among the frames read
    number: int  # the frame number the file gives
    mask: np.ndarray  # (296,) bool: what this frame's mask line said
    values: np.ndarray  # (296,) int64, file units; unmasked BAPs keep their previous value
    line: int  # line of the values record (1-based)


@dataclass(eq=False)
class BapClip:
    """A whole `.bap` animation in standard numbering and standard units (1e-5 rad, mm)."""

    version: str
    name: str
    fps: float
    values: np.ndarray  # (F, 296) int64, held: unmasked BAPs keep the previous value (from 0)
    masks: np.ndarray  # (F, 296) bool, what the file said
    frame_numbers: np.ndarray  # (F,) int64
    nbaps: int  # 186 or 296: the mask length in the file
    source: str = ""
    diagnostics: list[Diagnostic] = field(default_factory=list)  # what reading it found
    declared_frames: int | None = None  # the header's nframes

    def __post_init__(self) -> None:
        frames = len(self.frame_numbers)
        if self.values.shape != (frames, NUM_BAPS) or self.masks.shape != (frames, NUM_BAPS):
            raise ValueError(
                f"BapClip needs ({frames}, {NUM_BAPS}) values and masks, got "
                f"{self.values.shape} and {self.masks.shape}"
            )

    @property
    def num_frames(self) -> int:
        return len(self.frame_numbers)

    @property
    def duration(self) -> float:
        """Seconds: one frame period per frame."""
        return self.num_frames / self.fps

    @property
    def header(self) -> BapHeader:
        nframes = self.num_frames if self.declared_frames is None else self.declared_frames
        return BapHeader(self.version, self.name, self.fps, nframes)

    def si_values(self) -> np.ndarray:
        """(F, 296) float64: radians for rotations, metres for 181-183."""
        return self.values * UNIT_SI

    def moving(self) -> np.ndarray:
        """BAP numbers (1-based) whose held value is ever non-zero."""
        return np.flatnonzero(self.values.any(axis=0)) + 1
