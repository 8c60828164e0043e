"""Bodies for the pose tests: joints only, since the pose layer needs no geometry.

`hanim_body`: the 89 joints of the H-Anim 1.1 default skeleton (metres), taken from the built-in
avatar, which is authored at exactly those centres (tools/make_avatar.py), so these tests run in
a clean clone. `nancy_body`: Nancy's 17 joints with her own parents and centres (no clavicles,
three vertebrae), from the facts in shared/data/spec/hanim_joints.csv (real data).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

from snhc.content.model import Body, Joint


def _rows(shared_data: Path) -> list[dict[str, str]]:
    with open(shared_data / "spec" / "hanim_joints.csv", newline="") as f:
        return [r for r in csv.DictReader(f) if r["type"] == "joint"]


def _body(name: str, entries: list[tuple[str, str, str]], metres_per_unit: float = 1.0) -> Body:
    """entries: (joint, parent name or '', centre 'x y z' in metres)."""
    index = {joint: i for i, (joint, _, _) in enumerate(entries)}
    joints = [
        Joint(joint, index[parent] if parent else -1,
              np.array([float(v) for v in centre.split()]) / metres_per_unit)
        for joint, parent, centre in entries
    ]
    return Body(name, joints, [], [], metres_per_unit=metres_per_unit)


def _default_entries() -> list[tuple[str, str, str]]:
    """(joint, parent, centre) of the H-Anim default skeleton, read off the built-in avatar."""
    from snhc.content.pack import DEFAULT_PACK, load_pack

    avatar = load_pack(DEFAULT_PACK)
    names = [j.name for j in avatar.joints]
    return [(j.name, names[j.parent] if j.parent >= 0 else "",
             " ".join(repr(float(v) * avatar.metres_per_unit) for v in j.center))
            for j in avatar.joints]


@pytest.fixture(scope="session")
def hanim_rows(shared_data: Path) -> list[dict[str, str]]:
    return _rows(shared_data)


@pytest.fixture(scope="session")
def hanim_body() -> Body:
    return _body("hanim", _default_entries())


@pytest.fixture(scope="session")
def nancy_body(hanim_rows) -> Body:
    entries = [(r["name"], r["nancy_parent"], r["nancy_center_m"])
               for r in hanim_rows if r["in_nancy"] == "yes"]
    return _body("nancy", entries)


@pytest.fixture(scope="session")
def make_body(request):
    """make_body(kind, metres_per_unit=1.0, shuffle=None): a fresh body, optionally in cm or
    with its joints listed in a shuffled order (children before parents). "nancy" needs the
    real data; "hanim" does not."""

    def make(kind: str, metres_per_unit: float = 1.0, shuffle: int | None = None) -> Body:
        if kind == "nancy":
            rows = [r for r in request.getfixturevalue("hanim_rows") if r["in_nancy"] == "yes"]
            entries = [(r["name"], r["nancy_parent"], r["nancy_center_m"]) for r in rows]
        else:
            entries = _default_entries()
        if shuffle is not None:
            order = np.random.default_rng(shuffle).permutation(len(entries))
            entries = [entries[i] for i in order]
        return _body(kind, entries, metres_per_unit)

    return make
