"""Mutated, truncated and random input derived from the real models: the parser returns a
Scene or raises a ParseError naming file, line and column. Nothing else, and never a hang."""

from __future__ import annotations

import random
import re
import warnings

import mutations
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mutations import deadline

from snhc.content.errors import ParseError
from snhc.content.vrml import Scene, parse_file, parse_string

HEAD = "#VRML V2.0 utf8\n"
HANG = 60.0  # seconds a parse may take before it counts as a hang (a limit, not a budget)
SOURCES = ["vrml/nancy_3name3d_v1.2b.wrl", "vrml/freewrl_hanim/decompressed/dork-extern.wrl",
           "vrml/NancyPrototypes_xj3d.wrl", "vrml/freewrl_hanim/decompressed/SphereMan_1.1.wrl"]
X3D_SOURCES = ["x3d/NancyNativeTags.x3d", "x3d/BoxMan.x3d"]
TOKENS = ["{", "}", "[", "]", '"', "DEF", "USE", "PROTO", "EXTERNPROTO", "IS", "ROUTE", "TO",
          "NULL", "TRUE", "#", "\n", "0x", "-", "1e999", ".", ",", "\\", "\x00", "Joint",
          "Transform", "children", "field", "SFNode", "eventIn", "<", ">", "/>", "'", "&",
          "<![CDATA[", "&amp;", "USE='", "DEF='", "containerField='", "<ProtoInstance>",
          "<IS>", "<connect", "<node>", "<field>", "<Scene>", "</X3D>", "\u00e9", "\ud7ff",
          "\U0001f600"]


def check(text: str, filename: str) -> str:
    """Parse; return 'ok' or 'error', failing on anything other than a located ParseError."""
    try:
        with deadline(HANG), warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)  # no numpy overflow chatter either
            scene = parse_string(text, filename)
    except ParseError as exc:
        assert exc.file == filename, (exc, text)
        assert 1 <= exc.line <= text.count("\n") + 1 and exc.column >= 1, (exc, text)
        return "error"
    assert isinstance(scene, Scene)
    assert all(d.code.startswith(("vrml/", "x3d/")) and d.line >= 1 for d in scene.diagnostics)
    return "ok"


def mutate(rng: random.Random, text: str) -> str:
    return mutations.mutate(rng, text, TOKENS)


def balanced_end(text: str, open_at: int) -> int | None:
    """Offset just past the '}' matching the '{' at open_at (strings and comments skipped)."""
    depth, i = 0, open_at
    while i < len(text):
        ch = text[i]
        if ch == '"':
            i = text.find('"', i + 1)
            while i > 0 and text[i - 1] == "\\":
                i = text.find('"', i + 1)
            if i < 0:
                return None
        elif ch == "#":
            i = text.find("\n", i)
            if i < 0:
                return None
        elif ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth == 0:
                return i + 1
        i += 1
    return None


def whole_node(rng: random.Random, source: str) -> str:
    """A complete node of the file (its type name up to its closing brace), if one is found."""
    for _ in range(20):
        brace = source.find("{", rng.randrange(len(source)))
        if brace < 0:
            continue
        start = brace
        while start > 0 and source[start - 1] in " \t":
            start -= 1
        while start > 0 and (source[start - 1].isalnum() or source[start - 1] == "_"):
            start -= 1
        end = balanced_end(source, brace)
        if end is not None and end - start < 3000 and source[start:brace].strip():
            return source[start:end]
    return "Group {}"


def vrml_case(rng: random.Random, source: str) -> str:
    pick = rng.random()
    if pick < 0.25:  # the file's own beginning: header and PROTO definitions
        return mutate(rng, source[: rng.randint(200, 4000)])
    if pick < 0.5:  # an arbitrary window of the file
        start = rng.randrange(len(source))
        return mutate(rng, HEAD + source[start:start + rng.randint(50, 1500)])
    # A complete node, left intact a third of the time.
    text = HEAD + whole_node(rng, source)
    return text if rng.random() < 0.33 else mutate(rng, text)


def whole_element(rng: random.Random, lines: list[str]) -> str:
    """A complete element of a pretty-printed X3D file (one tag per line), found by depth."""
    for _ in range(20):
        start = rng.randrange(len(lines))
        m = re.match(r"\s*<([A-Za-z]\w*)", lines[start])
        if m is None or m.group(1) in ("X3D", "Scene", "head"):
            continue
        depth = 0
        for end in range(start, min(len(lines), start + 200)):
            line = lines[end].strip()
            if line.startswith("</"):
                depth -= 1
            elif line.startswith("<") and not line.startswith("<!--"):
                depth += 0 if line.endswith("/>") else 1
            if depth == 0:
                return "".join(lines[start:end + 1])
    return "<Group/>"


def x3d_case(rng: random.Random, lines: list[str]) -> str:
    if rng.random() < 0.4:  # an arbitrary run of lines
        start = rng.randrange(len(lines))
        body = "".join(lines[start:start + rng.randint(1, 30)])
        return mutate(rng, "<X3D><Scene>\n" + body + "</Scene></X3D>")
    text = "<X3D><Scene>\n" + whole_element(rng, lines) + "</Scene></X3D>"
    return text if rng.random() < 0.33 else mutate(rng, text)


@pytest.mark.slow
def test_seeded_mutations_of_real_models(shared_data):
    rng = random.Random(20261213)
    sources = [(shared_data / s).read_text("utf-8", "replace") for s in SOURCES]
    x3d_lines = [(shared_data / s).read_text("utf-8").splitlines(keepends=True)
                 for s in X3D_SOURCES]
    outcomes = {"ok": 0, "error": 0}
    for case in range(3000):
        if case % 4 == 3:
            text, name = x3d_case(rng, rng.choice(x3d_lines)), "fuzz.x3d"
        else:
            text, name = vrml_case(rng, rng.choice(sources)), "fuzz.wrl"
        outcomes[check(text, name)] += 1
    # Both outcomes occur many times: the cases reach deep into the grammar.
    assert outcomes["ok"] > 300 and outcomes["error"] > 300, outcomes


@pytest.mark.slow
@settings(max_examples=300, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.sampled_from(TOKENS + ["Group", "Shape", "point", "1", "2.5", '"s"', " "]),
                max_size=60))
def test_random_token_soup(tokens):
    check(HEAD + " ".join(tokens), "soup.wrl")
    check("<X3D><Scene>" + "".join(tokens) + "</Scene></X3D>", "soup.x3d")


@pytest.mark.slow
@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.text(max_size=300))
def test_random_text(text):
    check(text, "any.wrl")
    check(HEAD + text, "any.wrl")


@pytest.mark.parametrize("cut", range(0, 2000, 37))
def test_every_truncation_of_a_proto_header(data_file, cut):
    text = data_file("vrml/nancy_3name3d_v1.2b.wrl").read_text()[:cut]
    check(text, "cut.wrl")


@pytest.mark.slow
def test_mutated_gzip_files(shared_data, tmp_path):
    """Flipped, cut and inserted bytes in a real gzipped model: ParseError or a Scene."""
    packed = (shared_data / "vrml/freewrl_hanim/surprise.wrl").read_bytes()
    rng = random.Random(7)
    path = tmp_path / "m.wrl"
    outcomes = {"ok": 0, "error": 0}
    for _ in range(300):
        data = bytearray(packed)
        for _ in range(rng.randint(1, 4)):
            i = rng.randrange(len(data))
            op = rng.randrange(3)
            if op == 0:
                data[i] = rng.randrange(256)
            elif op == 1:
                del data[i:]
            else:
                data[i:i] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 8)))
        path.write_bytes(bytes(data))
        try:
            with deadline(HANG):
                parse_file(path)
            outcomes["ok"] += 1
        except ParseError as exc:
            assert exc.file == str(path) and exc.line >= 1 and exc.column >= 1, exc
            outcomes["error"] += 1
    assert outcomes["error"] > 200, outcomes
