"""The KayKit avatar as a writable copy whose JSON a test may edit (shared/data/avatars)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

KAYKIT = "avatars/kaykit_manny"
GLTF = "manny_med_mod.gltf"


@pytest.fixture
def kaykit(data_file, tmp_path):
    """A writable copy of the KayKit .gltf and its two files: edit(doc) -> the .gltf path."""
    folder = data_file(KAYKIT)
    for name in ("manny_med_mod.bin", "mannequin_texture.png"):
        shutil.copy(folder / name, tmp_path / name)
    original = json.loads((folder / GLTF).read_text())

    def edit(change=None, name: str = GLTF) -> Path:
        doc = json.loads(json.dumps(original))
        if change is not None:
            change(doc)
        path = tmp_path / name
        path.write_text(json.dumps(doc))
        return path

    return edit
