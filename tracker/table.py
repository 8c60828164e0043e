"""The per-frame measurement table (`snhc track --csv`): raw and filtered values side by side.

One row per analysed frame after the reference phase (frames without a person included, with
found=0 and empty measurements). Angles in degrees in the camera view (roll clockwise on
screen, turn with the nose towards image-left), positions in analysis pixels, BAP values in
file units (1e-5 rad) before (`raw`) and after the One-Euro filter. The last columns are the
face method's: the nod, which measures were held on the frame (1: the last trusted value is
given, it could not be measured), BAP 50 and why a measure was held; the background method
leaves the nod, BAP 50 and the reason empty. Format: docs/tracker.md.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from snhc.content.outputs import StagedWriter, cannot_write, check_file
from snhc.tracker.pipeline import Observation

COLUMNS = ("frame", "t", "found", "area", "cx", "cy", "theta_deg", "head_cx", "head_cy",
           "roll_deg", "turn_deg", "ratio", "bap48_raw", "bap49_raw", "bap48", "bap49",
           "nod_deg", "roll_held", "turn_held", "nod_held", "bap50_raw", "bap50", "held_reason")


class MeasurementTable(StagedWriter):
    """The table written row by row to a staged temporary (`snhc.content.outputs`), flushed as
    it goes; `close()` puts it in place, `finish()` only closes it."""

    def __init__(self, path: str | Path) -> None:
        check_file(path, suffixes=(".csv",), what="the measurement table")
        super().__init__(path)
        try:
            self._file = open(self.temporary, "w", newline="")  # closed by finish()
            self._csv = csv.writer(self._file)
            self._csv.writerow(COLUMNS)
        except OSError as exc:
            self.abort()
            raise cannot_write(self.path, exc) from None

    def write(self, obs: Observation) -> None:
        raw, val = obs.raw, obs.values  # a found observation carries both
        if not obs.found or raw is None or val is None:
            self._csv.writerow([obs.frame, f"{obs.t:.4f}", 0, obs.area] + [""] * 18
                               + [obs.held_reason])
        else:
            turn = _deg(obs.turn) if obs.calibrated else ""
            nodded = bool(obs.mask[49])  # the face method sets BAP 50
            self._csv.writerow([
                obs.frame, f"{obs.t:.4f}", 1, obs.area, f"{obs.cx:.2f}", f"{obs.cy:.2f}",
                _deg(obs.theta), f"{obs.head_cx:.2f}", f"{obs.head_cy:.2f}", _deg(obs.roll),
                turn, f"{obs.ratio:.4f}" if math.isfinite(obs.ratio) else "", raw[47], raw[48],
                val[47], val[48],
                _deg(obs.nod) if nodded and obs.calibrated else "", int(obs.roll_held),
                int(obs.turn_held),
                int(obs.nod_held), raw[49] if nodded else "", val[49] if nodded else "",
                obs.held_reason])
        self._file.flush()

    def _finish(self) -> None:
        self._file.close()


def _deg(rad: float) -> str:
    return f"{math.degrees(rad):.2f}"
