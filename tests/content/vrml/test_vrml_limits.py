"""Bounded work and memory: the lazy line index, numeric runs in bulk, the per-file budget of
values read one by one, X3D entity expansion, and local files behind linked folders."""

from __future__ import annotations

import bisect
import random
import re

import numpy as np
import pytest

import snhc.content.vrml.lexer
from snhc.content.errors import ParseError
from snhc.content.vrml import parse_file, parse_string
from snhc.content.vrml.lexer import MAX_ITEMS, Source

HEAD = "#VRML V2.0 utf8\n"


@pytest.mark.parametrize("seed, size", [(1, 0), (2, 1), (3, 5000), (4, 20000)])
def test_line_index_agrees_with_a_list_of_line_starts(seed, size):
    rng = random.Random(seed)
    text = "".join(rng.choice("ab\n" if seed % 2 else "a" * 9 + "\n") for _ in range(size))
    src = Source(text, "f")
    starts = [0] + [m.end() for m in re.finditer("\n", text)]
    for pos in [*range(0, size + 1, 13), size]:
        line = bisect.bisect_right(starts, pos)
        assert src.loc(pos) == ("f", line, pos - starts[line - 1] + 1), pos


def _numbers(field: str, values: str):
    return parse_string(f"{HEAD}Shape {{ geometry IndexedFaceSet {{ {field} [ {values} ] }} }}",
                        "n.wrl").roots[0].fields["geometry"].fields[field]


def test_numeric_runs_in_bulk():
    assert _numbers("coordIndex", "0x1F, -0x2 3,4 # comment\n 5").tolist() == [31, -2, 3, 4, 5]
    assert _numbers("coordIndex", " \n ").tolist() == []
    assert np.array_equal(_numbers("texCoordIndex", "007 -1"), [7, -1])


@pytest.mark.parametrize("field, values, column, words", [
    ("coordIndex", "1 2 99999999999999999999", 52, "integer out of range"),
    ("coordIndex", "1 0x1G", 50, "expected an integer"),
    ("coordIndex", "1 1.5", 50, "expected an integer"),
])
def test_numeric_run_errors_point_at_the_token(field, values, column, words):
    with pytest.raises(ParseError, match=words) as err:
        _numbers(field, values)
    assert (err.value.line, err.value.column) == (2, column)


def test_hex_is_not_a_float():
    text = HEAD + "Coordinate { point [ 0x10 0 0 ] }"
    with pytest.raises(ParseError, match="expected a number, found '0x10'") as err:
        parse_string(text, "h.wrl")
    assert (err.value.line, err.value.column) == (2, 22)


@pytest.mark.parametrize("body, item", [
    ("WorldInfo {{ info [ {items} ] }}", '"ab"'),
    ("Transform {{ bogus [ {items} ] }}", '"ab"'),
    ("Transform {{ bogus [ {items} ] }}", "TRUE"),
    ("Transform {{ bogus 1 {items} }}", "2.5"),
    ("PixelTexture {{ image {n} 1 1 {items} }}", "0xff"),
])
def test_values_read_one_by_one_are_budgeted(body, item, monkeypatch):
    """(The hostile-input test meets the real limit, MAX_ITEMS; here it is 1000.)"""
    assert MAX_ITEMS == 1 << 18
    monkeypatch.setattr(snhc.content.vrml.lexer, "MAX_ITEMS", 1000)

    def text(n: int) -> str:
        return HEAD + body.format(n=n, items=" ".join([item] * n))

    with pytest.raises(ParseError, match="more than 1000 values read one by one") as err:
        parse_string(text(1001), "s.wrl")
    assert err.value.line == 2 and err.value.column > (len(item) + 1) * 990
    parse_string(text(990), "s.wrl")


def _x3d(entities: str, use: str) -> str:
    return (f'<?xml version="1.0"?>\n<!DOCTYPE X3D [{entities}]>\n'
            f"<X3D><Scene><WorldInfo title='{use}'/></Scene></X3D>\n")


def test_entities_counted_after_expansion():
    laughs = '<!ENTITY a0 "lol">' + "".join(
        f'<!ENTITY a{i} "' + f"&a{i - 1};" * 10 + '">' for i in range(1, 10))
    with pytest.raises(ParseError, match=r"about 3\d{9} characters once its entities") as err:
        parse_string(_x3d(laughs, "&a9;"), "b.x3d")
    assert err.value.line == 2
    with pytest.raises(ParseError, match="once its entities are expanded"):
        parse_string(_x3d('<!ENTITY e "' + 'x' * 20 + '">', "&e;" * 500), "b.x3d", max_bytes=3000)
    scene = parse_string(_x3d('<!ENTITY e "xyz">', "&e;&e;"), "ok.x3d")
    assert scene.roots[0].fields["title"] == "xyzxyz"


def test_local_files_behind_a_linked_folder(tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    (real / "part.wrl").write_text(HEAD + "Group {}\n")
    (tmp_path / "outside.wrl").write_text(HEAD + "Group {}\n")
    (real / "m.wrl").write_text(HEAD + 'Inline { url "part.wrl" } Inline { url "../outside.wrl" }')
    (tmp_path / "link").symlink_to(real)
    scene = parse_file(tmp_path / "link" / "m.wrl")
    inside, outside = scene.roots
    assert [n.type for n in inside.body] == ["Group"] and outside.body is None
    assert any("leaves the model folder" in w for w in map(str, scene.diagnostics))


def test_a_model_and_its_inline_files_share_the_limits(tmp_path, monkeypatch):
    """max_bytes and the item budget hold for the model with all its Inline files: 256 files
    of 63 MiB each (or of 262,144 strings each) are not 256 times the work."""
    monkeypatch.setattr(snhc.content.vrml.lexer, "MAX_ITEMS", 1000)
    part = HEAD + "WorldInfo { info [ " + '"ab" ' * 600 + "] }\n"  # 3,022 characters
    for k in range(3):
        (tmp_path / f"p{k}.wrl").write_text(part)
    top = tmp_path / "m.wrl"
    top.write_text(HEAD + "".join(f'Inline {{ url "p{k}.wrl" }}\n' for k in range(3)))
    with pytest.raises(ParseError, match="more than 1000 values") as err:
        parse_file(top)  # 1,800 strings in all: p1 runs out, then the model's next URL
    assert (err.value.file, err.value.line) == (str(top), 4)
    monkeypatch.setattr(snhc.content.vrml.lexer, "MAX_ITEMS", 1 << 18)
    scene = parse_file(top, max_bytes=7000)  # room for two parts after the top file
    assert [n.body is not None for n in scene.roots] == [True, True, False]
    assert any("p2.wrl not loaded" in w and "limit (max_bytes)" in w
               for w in map(str, scene.diagnostics))
