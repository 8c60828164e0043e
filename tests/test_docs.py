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
- ```text API sketches say what the code has: each `class Name(Base)` exists and derives from
  Base, each `name(params)` / `.method(params)` exists and takes those parameters, each listed
  attribute exists. Modules named in any fenced block (diagrams too) resolve.
- Docstrings: their backticked names resolve, and their indented examples run their imports and
  use only `snhc.` names that exist. Pages the code cites are in the repository.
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
import textwrap
from functools import cache
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
DOCS = sorted([REPO / "README.md", *(REPO / "docs").glob("*.md")])
RUN_FOR_REAL = {"README.md", "api.md"}
PARTS = ("content", "engine", "tracker", "tools")
FILE_SUFFIXES = {"py", "bap", "glsl", "md", "toml", "wrl", "bdp", "json", "csv", "x3d", "gz",
                 "mp4", "gif", "png", "bvh", "glb", "gltf", "txt", "sh", "avi", "wav", "xml",
                 "yml", "yaml", "cfg", "wrz", "jpg", "npz", "npy", "log", "ini", "html", "lod"}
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


# -- fenced sketches and docstrings ----------------------------------------------------------
BLOCK = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)
NOT_OURS = {"python", "json", "vrml", "xml"}  # checked above, or another language's text
SKETCH_LINE = re.compile(r"(?P<indent>\s*)(?:class\s+(?P<cls>\w+)\s*(?:\((?P<bases>[^)]*)\))?"
                         r"\s*:?(?P<tail>.*)|def\s+(?P<meth>\w+)\s*(?P<margs>\(.*)"
                         r"|(?P<call>\.?[A-Za-z_][\w.]*)\s*(?P<args>\(.*)"
                         r"|(?P<name>[A-Za-z_]\w*)\s*[:=].*)$")


def fenced(doc: Path, kinds: set[str] | None = None) -> list[str]:
    """The fenced blocks of `doc` whose language is in `kinds` (None: every one not ours)."""
    return [text for lang, text in BLOCK.findall(doc.read_text(encoding="utf-8"))
            if (lang in kinds if kinds is not None else lang not in NOT_OURS)]


def _split(text: str, sep: str) -> list[str]:
    """`text` split at `sep` outside brackets and quotes."""
    out, depth, quote, start = [], 0, "", 0
    for i, ch in enumerate(text):
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        elif ch == sep and depth == 0:
            out.append(text[start:i])
            start = i + 1
    return [*out, text[start:]]


def _inside(text: str) -> str:
    """What the parentheses opening `text` hold."""
    depth = 0
    for i, ch in enumerate(text):
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if depth == 0:
            return text[1:i]
    return text[1:]


def _uncomment(line: str) -> str:
    quote = ""
    for i, ch in enumerate(line):
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch == "#":
            return line[:i]
    return line


def sketch_statements(block: str) -> list[str]:
    """A ```text sketch's lines without comments, a line with a bracket left open or a comma at
    its end joined to the next, and `a; b` split in two (not on a class line, where `;`
    separates attributes)."""
    out: list[str] = []
    pending = ""
    for raw in block.splitlines():
        line = _uncomment(raw).rstrip()
        pending = f"{pending} {line.strip()}" if pending else line
        if (pending.count("(") + pending.count("[") > pending.count(")") + pending.count("]")
                or pending.endswith(",")):
            continue
        first, *more = [pending] if pending.lstrip().startswith("class ") else _split(pending, ";")
        out += [s for s in (first, *(s.strip() for s in more)) if s.strip()]
        pending = ""
    return out


def _params(args: str) -> list[str]:
    names = []
    for piece in _split(_inside(args), ","):
        found = re.match(r"\s*([A-Za-z_]\w*)", piece)
        if found and not piece.strip().startswith("*"):
            names.append(found.group(1))
    return names


def _takes(obj: object, names: list[str]) -> bool:
    try:
        sig = inspect.signature(obj)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return True  # a builtin: nothing to compare
    kinds = {p.kind for p in sig.parameters.values()}
    if inspect.Parameter.VAR_KEYWORD in kinds:
        return True
    return set(names) <= set(sig.parameters)


def _defined(name: str) -> list[object]:
    """Everything in snhc called `name`: classes, functions, module-level values."""
    head, *rest = name.split(".")
    found = [m for m in snhc_modules().values() if hasattr(m, head)]
    objs = list({id(o): o for o in (getattr(m, head) for m in found)}.values())
    for attr in rest:
        objs = [getattr(o, attr) for o in objs if hasattr(o, attr)]
    return objs


def sketch_problems(block: str) -> list[str]:
    """What a ```text API sketch says that the code does not: a class, function or value that
    does not exist, a base class it lacks, a parameter it does not take, an attribute it lacks."""
    problems: list[str] = []
    current: list[type] = []
    for statement in sketch_statements(block):
        m = SKETCH_LINE.fullmatch(statement)
        if m is None or statement.lstrip().startswith("@"):
            continue
        if m["cls"]:
            current = [c for c in snhc_classes().get(m["cls"], [])]
            if not current:
                problems.append(f"no class {m['cls']}")
            for base in filter(None, (b.strip() for b in (m["bases"] or "").split(","))):
                if not any(base in {k.__name__ for k in c.__mro__} for c in current):
                    problems.append(f"{m['cls']} does not derive from {base}")
            for piece in _split(m["tail"], ";" if ";" in m["tail"] else ","):
                attr = re.match(r"\s*([A-Za-z_]\w*)", piece)
                if current and attr and not any(has_attribute(c, attr[1]) for c in current):
                    problems.append(f"{m['cls']} has no {attr[1]}")
        elif m["meth"] or (m["call"] and m["call"].startswith(".")):
            name, args = (m["meth"], m["margs"]) if m["meth"] else (m["call"][1:], m["args"])
            methods = [getattr(c, name) for c in current if hasattr(c, name)]
            if current and not methods:
                problems.append(f"{current[0].__name__} has no method {name}")
            elif methods and not any(_takes(f, _params(args)) for f in methods):
                problems.append(f".{name}({_inside(args)}): the code takes other parameters")
        elif m["call"]:
            objs = _defined(m["call"])
            current = [o for o in objs if inspect.isclass(o)]
            if not objs:
                problems.append(f"no {m['call']} in snhc")
            elif not any(_takes(o, _params(m["args"])) for o in objs):
                problems.append(f"{m['call']}({_inside(m['args'])}): the code takes other "
                                "parameters")
        elif m["name"] and m["indent"] and current:
            if not any(has_attribute(c, m["name"]) for c in current):
                problems.append(f"{current[0].__name__} has no {m['name']}")
        elif m["name"] and not m["indent"] and not _defined(m["name"]):
            problems.append(f"no {m['name']} in snhc")
    return problems


@pytest.mark.parametrize("doc", [d for d in DOCS if fenced(d, {"text"})], ids=lambda p: p.name)
def test_text_sketches_match_the_code(doc):
    problems = [p for block in fenced(doc, {"text"}) for p in sketch_problems(block)]
    assert not problems, f"{doc.name}'s ```text sketches: {problems}"


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_modules_named_in_fenced_blocks_exist(doc):
    """Diagrams and sketches name modules (`content.bap.reader`): each must resolve."""
    dotted = re.compile(r"\b((?:snhc|content|engine|tracker|tools)(?:\.[A-Za-z_]\w*)+)")
    named = {n for block in fenced(doc) for n in dotted.findall(block)}
    broken = sorted(n for n in named if resolve(n) is False)
    assert not broken, f"{doc.name}'s fenced blocks name what does not exist: {broken}"


def docstrings() -> list[tuple[str, str]]:
    """(where, text) for every module, class and function docstring of the package."""
    out = []
    for name, module in sorted(snhc_modules().items()):
        path = getattr(module, "__file__", None)
        if not path:
            continue
        tree = ast.parse(Path(path).read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
                text = ast.get_docstring(node)
                if text:
                    out.append((f"{name}:{getattr(node, 'name', '')}", text))
    return out


def test_names_in_docstrings_resolve():
    broken = sorted({f"{where}: {m}" for where, text in docstrings()
                     for m in TICKED.findall(text) if resolve(m) is False})
    assert not broken, f"docstrings cite names that do not exist: {broken}"


def docstring_examples() -> list[tuple[str, ast.Module]]:
    """The indented blocks of docstrings that parse as Python (shell lines do not)."""
    found = []
    for where, text in docstrings():
        for block in re.findall(r"(?:^(?: {4}|\t).*\n?)+", text, re.M):
            try:
                tree = ast.parse(textwrap.dedent(block))
            except SyntaxError:
                continue
            if any(isinstance(n, ast.Import | ast.ImportFrom | ast.Assign) for n in tree.body):
                found.append((where, tree))
    return found


def test_docstring_examples_import_and_name_what_exists():
    """A docstring's example runs its imports, and every `snhc.NAME...` it uses exists."""
    assert docstring_examples(), "no docstring example found: the search is broken"
    broken = []
    for where, tree in docstring_examples():
        imports = [n for n in tree.body if isinstance(n, ast.Import | ast.ImportFrom)]
        exec(compile(ast.Module(imports, []), where, "exec"), {})
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and ast.unparse(node).startswith("snhc."):
                if resolve(ast.unparse(node)) is False:
                    broken.append(f"{where}: {ast.unparse(node)}")
    assert not broken, f"docstring examples use names that do not exist: {broken}"


def test_pages_the_code_cites_are_in_the_repository():
    """A page the code or the tests cite (docs/pose.md, README.md) is in the repository; one
    outside it is cited by its path (`../shared/docs/...`), never by a bare name."""
    cited = re.compile(r"(?<![\w./-])((?:docs/)?[\w-]+\.md)\b")
    files = [*(REPO / "snhc").glob("*.py"),  # the parts once each, by their own folders
             *(p for top in (*PARTS, "tests", "benchmarks") for p in (REPO / top).rglob("*.py"))]
    missing = sorted({f"{p.relative_to(REPO)}: {name}" for p in files
                      for name in cited.findall(p.read_text(encoding="utf-8"))
                      if not ((REPO / name).exists() or (REPO / "docs" / name).exists())})
    assert not missing, f"the code cites pages that are not in the repository: {missing}"
