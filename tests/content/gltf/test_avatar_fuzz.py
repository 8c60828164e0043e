"""Mutated glTF documents (the KayKit avatar's JSON, values swapped for others of the wrong type
or range, keys deleted, lists emptied): the loader returns an avatar or raises one SnhcError
line naming the file, nothing else (no numpy or Python exception)."""

from __future__ import annotations

import json
import random
import shutil

import numpy as np
import pytest

from snhc.content.errors import SnhcError
from snhc.content.gltf import load_avatar

VALUES = [None, -1, 0, 1, 7, 10**9, 2.5, float("nan"), "x", "", [], [0], [1, 2], {}, {"a": 1},
          True, [[0.1] * 4] * 4]


def paths(node, prefix=()):
    """Every (container, key) in the document."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield node, k
            yield from paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield node, i
            yield from paths(v, (*prefix, i))


def mutate(rng: random.Random, doc: dict) -> dict:
    doc = json.loads(json.dumps(doc))
    spots = list(paths(doc))
    for _ in range(rng.randint(1, 3)):
        container, key = rng.choice(spots)
        if isinstance(container, dict) and rng.random() < 0.3:
            container.pop(key, None)
        else:
            try:
                container[key] = rng.choice(VALUES)
            except (IndexError, KeyError):
                pass
        spots = list(paths(doc))
    return doc


@pytest.mark.slow
def test_mutated_documents_load_or_fail_in_one_line(data_file, tmp_path):
    folder = data_file("avatars/kaykit_manny")
    for name in ("manny_med_mod.bin", "mannequin_texture.png"):
        shutil.copy(folder / name, tmp_path / name)
    source = json.loads((folder / "manny_med_mod.gltf").read_text())
    rng = random.Random(20261222)
    path = tmp_path / "fuzz.gltf"
    outcomes = {"avatar": 0, "error": 0}
    with np.errstate(all="ignore"):
        for _ in range(120):
            path.write_text(json.dumps(mutate(rng, source)))
            try:
                avatar = load_avatar(path)
            except SnhcError as exc:
                text = str(exc)
                assert text.startswith(str(path)) and "\n" not in text, text
                outcomes["error"] += 1
                continue
            assert avatar.body.joints and avatar.body.segments
            assert all(np.isfinite(s.positions).all() for s in avatar.body.segments)
            outcomes["avatar"] += 1
    assert outcomes["error"] > 50 and outcomes["avatar"] > 5, outcomes
