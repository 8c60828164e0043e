"""Reading model files: size limits, gzip, text decoding, VRML vs X3D, and local URLs.

Inline and EXTERNPROTO URLs are resolved only to files inside the folder of the model that
was opened (never the network): `http:` and other schemes, and paths that escape that
folder, are refused with a warning.
"""

from __future__ import annotations

import os
import re
import sys
import zlib
from contextlib import contextmanager
from pathlib import Path

from snhc.content.diagnostics import Diagnostic
from snhc.content.errors import ParseError, SnhcError
from snhc.content.vrml.lexer import Items, Source, drawing_on
from snhc.content.vrml.parser import Parser
from snhc.content.vrml.protos import Budget, ProtoDef
from snhc.content.vrml.scene import Loc, Node, Scene
from snhc.content.vrml.x3d import X3DReader

MAX_BYTES = 64 << 20
MAX_DEPTH = 256
MAX_NODES = 2_000_000
MAX_FILES = 256  # external files one model may pull in

_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")
_XML_START = re.compile(r"\s*<")


def parse_file(path: str | Path, *, max_bytes: int = MAX_BYTES, max_depth: int = MAX_DEPTH,
               max_nodes: int = MAX_NODES) -> Scene:
    """Parse a .wrl, .wrl.gz (or gzipped .wrl) or .x3d file into a Scene."""
    path = Path(path)
    loader = Loader(path.parent, max_bytes, max_depth, max_nodes)
    return loader.load(path)


def parse_string(text: str, filename: str = "<string>", *, max_bytes: int = MAX_BYTES,
                 max_depth: int = MAX_DEPTH, max_nodes: int = MAX_NODES,
                 base_dir: str | Path | None = None) -> Scene:
    """Parse VRML97 text (or X3D XML, if it starts with '<' or the name ends in .x3d).

    Inline/EXTERNPROTO URLs are resolved inside `base_dir` when it is given.
    """
    if len(text) > max_bytes:
        raise ParseError(f"text is {len(text)} characters, over the {max_bytes} limit "
                         "(max_bytes)", filename, 1, 1)
    loader = Loader(Path(base_dir) if base_dir else None, max_bytes, max_depth, max_nodes)
    loader.bytes_left -= len(text)
    return loader.parse_text(text, filename)


@contextmanager
def _recursion_room(depth: int):
    """Nesting costs a few Python frames per level: make room for max_depth levels."""
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, 12 * depth + 1000))
    try:
        yield
    finally:
        sys.setrecursionlimit(old)


def read_text(path: Path, max_bytes: int) -> tuple[str, Diagnostic | None]:
    """The decoded text of a file (gunzipped if it is gzip data) and a decoding warning."""
    name = str(path)
    try:
        size = path.stat().st_size
        if size > max_bytes:
            raise ParseError(f"file is {size} bytes, over the {max_bytes} limit (max_bytes)",
                             name, 1, 1)
        data = path.read_bytes()
    except OSError as exc:
        raise SnhcError(f"{name}: cannot read: {exc.strerror or exc}") from None
    if data[:2] == b"\x1f\x8b":
        data = gunzip(data, name, max_bytes)
    return decode(data, name)


def gunzip(data: bytes, name: str, max_bytes: int) -> bytes:
    """Decompress gzip data, refusing output over max_bytes (a gzip bomb stops early)."""
    inflater = zlib.decompressobj(16 + zlib.MAX_WBITS)
    try:
        out = inflater.decompress(data, max_bytes + 1)
    except zlib.error as exc:
        raise ParseError(f"corrupt gzip data: {exc}", name, 1, 1) from None
    if len(out) > max_bytes:
        raise ParseError(f"decompressed size over the {max_bytes} byte limit (max_bytes)",
                         name, 1, 1)
    if not inflater.eof:
        raise ParseError("truncated gzip data", name, 1, 1)
    return out


def decode(data: bytes, name: str) -> tuple[str, Diagnostic | None]:
    """UTF-8 text (UTF-16 with a byte order mark, as some X3D editors write it); text that
    is not valid UTF-8 is read as Latin-1, with a warning."""
    if data[:2] in (b"\xff\xfe", b"\xfe\xff"):
        try:
            return data.decode("utf-16"), None
        except UnicodeDecodeError:
            raise ParseError("bad UTF-16 text", name, 1, 1) from None
    try:
        return data.decode("utf-8"), None
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        return data.decode("latin-1"), Diagnostic("vrml/encoding",
                                                  "not valid UTF-8: read as Latin-1", name, line,
                                                  column)


class Loader:
    """Parses one model and the local files it refers to, sharing limits and warnings."""

    def __init__(self, root: Path | None, max_bytes: int, max_depth: int,
                 max_nodes: int) -> None:
        self.root = root.resolve() if root is not None else None
        self.max_bytes = max_bytes
        self.max_depth = max_depth
        self.budget = Budget(max_nodes)
        self.items = Items()  # values read one by one, over all the model's files
        self.bytes_left = max_bytes  # text read, over all the model's files
        self.diagnostics: list[Diagnostic] = []
        self.active: list[Path] = []  # files being parsed, to catch include cycles
        self.scenes: dict[Path, Scene] = {}

    def load(self, path: Path) -> Scene:
        text, warning = read_text(path, self.bytes_left)
        self.bytes_left -= len(text)  # a model and its Inline files share max_bytes
        if warning:
            self.diagnostics.append(warning)
        self.active.append(path.resolve())
        try:
            return self.parse_text(text, str(path))
        finally:
            self.active.pop()

    def parse_text(self, text: str, filename: str) -> Scene:
        text = text.removeprefix("\ufeff")
        with _recursion_room(self.max_depth), drawing_on(self.items):
            try:
                if _XML_START.match(text) or filename.lower().endswith(".x3d"):
                    reader = X3DReader(text, filename, self, self.budget, self.diagnostics,
                                       self.max_depth, max_bytes=self.max_bytes)
                    return reader.parse()
                parser = Parser(Source(text, filename), self, self.budget, self.diagnostics,
                                self.max_depth)
                return parser.parse()
            except RecursionError:
                raise ParseError("nesting too deep to parse", filename, 1, 1) from None

    # -- the Resolver protocol used by the parsers -------------------------------------

    def inline(self, urls: list[str], loc: Loc) -> list[Node] | None:
        found = self._local_file(urls, loc, "Inline")
        if found is None:
            return None
        scene = self._load_nested(found[0], loc)
        return None if scene is None else scene.roots

    def extern_proto(self, urls: list[str], loc: Loc) -> ProtoDef | None:
        found = self._local_file(urls, loc, "EXTERNPROTO")
        if found is None:
            return None
        path, fragment = found
        scene = self._load_nested(path, loc)
        if scene is None:
            return None
        if fragment:
            proto = scene.protos.get(fragment)
        else:
            proto = next(iter(scene.protos.values()), None)
        if proto is None:
            self._warn(loc, f"EXTERNPROTO: {path.name} has no PROTO {fragment or ''}".rstrip(),
                       "vrml/externproto")
        return proto

    # -- helpers -----------------------------------------------------------------------

    def _warn(self, loc: Loc, message: str, code: str) -> None:
        self.diagnostics.append(Diagnostic(code, message, *loc))

    def _local_file(self, urls: list[str], loc: Loc, what: str) -> tuple[Path, str] | None:
        """The first URL naming an existing file inside the model folder, with its #fragment."""
        if self.root is None:
            self._warn(loc, f"{what}: no model folder to resolve {urls} in (not loaded)",
                       "vrml/not-loaded")
            return None
        # both sides resolved: a model reached through a linked folder finds its own files
        base = os.path.realpath(os.path.dirname(os.path.abspath(loc[0])))
        reasons = []
        for url in urls:
            path_part, _, fragment = url.partition("#")
            if _SCHEME.match(url):
                reasons.append(f"refused network or non-local URL {url!r}")
                continue
            if not path_part:
                continue
            joined = os.path.normpath(os.path.join(base, path_part))
            if not self._inside(joined):
                reasons.append(f"refused {url!r}: it leaves the model folder")
            elif not os.path.isfile(joined):
                reasons.append(f"{url!r} not found")
            elif not self._inside(os.path.realpath(joined)):  # a symbolic link out of it
                reasons.append(f"refused {url!r}: it leaves the model folder")
            else:
                refused = [r for r in reasons if r.startswith("refused")]
                if refused:
                    self._warn(loc, f"{what}: " + "; ".join(refused), "vrml/refused-url")
                return Path(os.path.realpath(joined)), fragment
        self._warn(loc, f"{what} not loaded: " + ("; ".join(reasons) or "no URL"),
                   "vrml/not-loaded")
        return None

    def _inside(self, path: str) -> bool:
        root = str(self.root)
        return path == root or path.startswith(root.rstrip(os.sep) + os.sep)

    def _load_nested(self, path: Path, loc: Loc) -> Scene | None:
        if path in self.scenes:
            return self.scenes[path]
        if path in self.active:
            self._warn(loc, f"{path.name} includes itself (cycle): not loaded again", "vrml/cycle")
            return None
        if len(self.scenes) >= MAX_FILES:
            raise ParseError(f"more than {MAX_FILES} external files", *loc)
        try:
            scene = self.load(path)
        except ParseError as exc:
            self._warn(loc, f"{path.name} not loaded: {exc}", "vrml/not-loaded")
            scene = None
        if scene is not None:
            self.scenes[path] = scene
        return scene
