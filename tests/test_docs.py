"""Docs that cannot drift: their Python runs or at least imports, and the names they cite exist.

- README.md's and docs/api.md's ```python blocks run for real, from a folder outside the checkout
  (with ../shared/data reachable as in a clone beside it).
- Every other ```python block must compile and its import lines must run. Signature sketches that
  are not Python are fenced as ```text.
- Every backticked dotted name that points into snhc resolves: `snhc.content.pack.save_pack`,
  `content.pack` (read as snhc.content.pack), `Engine.view_points` (a class of snhc),
  `hanim.MAX_VISITS` (a module of snhc), `engine.view_points()` (an instance: `engine`, `clock`,
  `graph`, ... as in INSTANCES). File names (`body.bdp`) and other libraries (`np.ndarray`) are
  left alone.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import os
import pkgutil
import re
import subprocess
import sys
from functools import cache
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
DOCS = sorted([REPO / "README.md", *(REPO / "docs").glob("*.md")])
RUN_FOR_REAL = {"README.md", "api.md"}
PARTS = ("content", "engine", "tracker", "tools")
FILE_SUFFIXES = {"py", "bap", "glsl", "md", "toml", "wrl", "bdp", "json", "csv", "x3d", "gz",
                 "mp4", "gif", "png", "bvh", "glb", "gltf", "txt", "sh", "avi", "wav", "xml",
                 "yml", "yaml", "cfg", "wrz", "jpg", "npz", "npy", "log", "ini", "html"}
# lower-case names the docs use for an instance of a class
INSTANCES = {"engine": "Engine", "clock": "Clock", "graph": "JointGraph", "renderer": "Renderer",
             "body": "Body", "clip": "BapClip", "window": "Window", "binding": "ClipBinding",
             "tracker": "Tracker", "world": "World", "player": "Player", "conversion": "Conversion",
             "scene": "Scene"}
FENCE = re.compile(r"^```python\n(.*?)^```", re.S | re.M)
TICKED = re.compile(r"`([A-Za-z_]\w*(?:\.[A-Za-z_]\w*)+)(?:\(\))?`")


def python_blocks(path: Path) -> list[str]:
    return FENCE.findall(path.read_text(encoding="utf-8"))


@cache
def snhc_modules() -> dict[str, object]:
    """Every module of the package by dotted name (the tracker's need torch: imported too)."""
    import snhc

    found = {"snhc": snhc}
    for info in pkgutil.walk_packages(snhc.__path__, "snhc."):
        try:
            found[info.name] = importlib.import_module(info.name)
        except ImportError:
            continue
    for part in PARTS:  # subpackages mapped from the design's folders
        base = importlib.import_module(f"snhc.{part}")
        for info in pkgutil.walk_packages(base.__path__, f"snhc.{part}."):
            try:
                found[info.name] = importlib.import_module(info.name)
            except ImportError:
                continue
    return found


@cache
def entry_point_groups() -> set[str]:
    from importlib.metadata import entry_points

    return set(entry_points().groups)


@cache
def snhc_classes() -> dict[str, list[type]]:
    classes: dict[str, list[type]] = {}
    for module in snhc_modules().values():
        for name, obj in vars(module).items():
            if inspect.isclass(obj) and obj.__module__.startswith("snhc."):
                classes.setdefault(name, []).append(obj)
    return classes


def has_attribute(cls: type, name: str) -> bool:
    """On the class, a dataclass field, or assigned as self.NAME in its (or a base's) source."""
    if hasattr(cls, name) or any(name in getattr(k, "__annotations__", {}) for k in cls.__mro__):
        return True
    for klass in cls.__mro__:
        try:
            source = inspect.getsource(klass)
        except (OSError, TypeError):
            continue
        if re.search(rf"self\.{name}\b\s*(:[^=]*)?=", source) or f"self.{name}," in source:
            return True
    return False


def resolve(name: str) -> bool | None:
    """True: resolves; False: points into snhc and does not; None: not ours to check."""
    head, *rest = name.split(".")
    if rest[-1] in FILE_SUFFIXES or name in entry_point_groups():
        return None
    modules = snhc_modules()
    if head == "snhc" or (head in PARTS and f"snhc.{head}.{rest[0]}" in modules):
        return _walk(name if head == "snhc" else f"snhc.{name}", modules)
    by_last = [m for dotted, m in modules.items() if dotted.rsplit(".", 1)[-1] == head]
    if head[0].islower() and by_last and head not in INSTANCES:
        return any(_getattrs(m, rest) for m in by_last)
    cls_name = INSTANCES.get(head, head)
    classes = snhc_classes().get(cls_name)
    if not classes:
        return None
    return any(_class_attrs(c, rest) for c in classes)


def _walk(dotted: str, modules: dict[str, object]) -> bool:
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):  # the longest module prefix, then attributes
        module = modules.get(".".join(parts[:i]))
        if module is not None:
            return _getattrs(module, parts[i:])
    return False


def _getattrs(obj: object, names: list[str]) -> bool:
    for i, name in enumerate(names):
        if inspect.isclass(obj):
            return _class_attrs(obj, names[i:])
        if not hasattr(obj, name):
            return False
        obj = getattr(obj, name)
    return True


def _class_attrs(cls: type, names: list[str]) -> bool:
    if not has_attribute(cls, names[0]):
        return False
    if len(names) == 1:
        return True
    nxt = getattr(cls, names[0], None)
    return True if nxt is None else _getattrs(nxt, names[1:])


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_backticked_names_resolve(doc):
    text = doc.read_text(encoding="utf-8")
    broken = sorted({m for m in TICKED.findall(text) if resolve(m) is False})
    assert not broken, f"{doc.name} cites names that do not exist: {broken}"


@pytest.mark.parametrize("doc", [d for d in DOCS if d.name not in RUN_FOR_REAL],
                         ids=lambda p: p.name)
def test_python_blocks_compile_and_import(doc):
    for block in python_blocks(doc):
        tree = ast.parse(block, filename=str(doc))  # a sketch that is not Python: ```text
        imports = [n for n in tree.body if isinstance(n, ast.Import | ast.ImportFrom)]
        exec(compile(ast.Module(imports, []), str(doc), "exec"), {})


@pytest.mark.slow
@pytest.mark.parametrize("doc", sorted(RUN_FOR_REAL))
def test_worked_examples_run_outside_the_checkout(doc, shared_data, tmp_path):
    path = REPO / doc if doc == "README.md" else REPO / "docs" / doc
    blocks = python_blocks(path)
    assert blocks, f"{doc} has no Python example"
    work = tmp_path / "clone"
    work.mkdir()
    (tmp_path / "shared").symlink_to(shared_data.parent)  # ../shared/data as beside a clone
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    for block in blocks:
        code = block + ("\nimport importlib.util\n"
                        "assert importlib.util.find_spec('engine') is None\n")
        done = subprocess.run([sys.executable, "-c", code], cwd=work, env=env, text=True,
                              capture_output=True, timeout=300)
        assert done.returncode == 0, done.stderr[-3000:]
    assert any(work.joinpath("out").iterdir())  # the example rendered something


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_links_stay_inside_the_repository(doc):
    """Relative links resolve to files in the repo; nothing points at ../shared/docs."""
    text = doc.read_text(encoding="utf-8")
    for target in re.findall(r"\]\(([^)#\s]+)", text):
        if "://" in target:
            continue
        path = (doc.parent / target).resolve()
        assert path.is_relative_to(REPO) and path.exists(), f"{doc.name} links to {target}"
    assert "shared/docs" not in text, f"{doc.name} cites a file outside the repository"
