"""Make `engine.render` importable from this folder.

pytest's default (prepend) import mode puts `tests/` on sys.path, where `tests/engine/` is a
folder without `__init__.py`: Python then takes `engine` for a namespace package rooted in
tests/, and subpackages such as `engine.render` (unlike plain modules, which the editable
install's finder still resolves) are not found. Until pyproject sets
`pythonpath = ["."]` for pytest, put the repository first and drop a namespace `engine`.
"""

from __future__ import annotations

import sys
from pathlib import Path

REPO = str(Path(__file__).resolve().parents[3])

if REPO not in sys.path:
    sys.path.insert(0, REPO)
if getattr(sys.modules.get("engine"), "__file__", "") is None:  # a namespace package
    for name in [m for m in sys.modules if m == "engine" or m.startswith("engine.")]:
        del sys.modules[name]
