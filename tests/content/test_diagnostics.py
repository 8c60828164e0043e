"""`Diagnostic`: one typed finding per warning, its one line, its code; real files' own."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from snhc.content.diagnostics import Diagnostic
from snhc.content.errors import ParseError

REPO = Path(__file__).resolve().parents[2]
CODE = re.compile(r"""["']((?:vrml|x3d|hanim|geometry|content|bap|bvh|parse)/[a-z0-9-]+)["']""")
DOC_CODE = re.compile(r"`((?:vrml|x3d|hanim|geometry|content|bap|bvh|parse)/[a-z0-9-]+)`")


def test_its_line_is_where_then_what():
    assert str(Diagnostic("vrml/route", "ROUTE names 'x'", "m.wrl", 3, 7)) == \
        "m.wrl:3:7: ROUTE names 'x'"
    assert str(Diagnostic("bap/version", "version '9'", "a.bap")) == "a.bap: version '9'"
    assert str(Diagnostic("hanim/roots", "two roots")) == "two roots"
    assert Diagnostic("x/y", "m", "f", 4).where == "f:4"
    assert Diagnostic("x/y", "m", "", 4, 2).where == "line 4:2"
    assert Diagnostic("bvh/mapping", "m", severity="note").severity == "note"


def test_a_parse_error_carries_its_diagnostic():
    exc = ParseError("bad token", "m.wrl", 12, 5)
    assert str(exc) == "m.wrl:12:5: bad token"
    assert exc.diagnostic == Diagnostic("parse/error", "bad token", "m.wrl", 12, 5)
    assert (exc.message, exc.file, exc.line, exc.column) == ("bad token", "m.wrl", 12, 5)
    assert str(ParseError("empty", "a.bap", 1)) == "a.bap:1: empty"


def _source_codes() -> set[str]:
    found: set[str] = set()
    for part in ("content", "engine"):
        for path in (REPO / part).rglob("*.py"):
            found |= set(CODE.findall(path.read_text(encoding="utf-8")))
    return found


def test_every_code_in_the_code_is_in_the_api_docs_and_back():
    documented = set(DOC_CODE.findall((REPO / "docs" / "api.md").read_text(encoding="utf-8")))
    used = _source_codes()
    assert len(used) > 40
    assert used - documented == set(), "codes docs/api.md does not list"
    assert documented - used == set(), "codes docs/api.md lists that nothing raises"


def test_a_real_models_warnings_are_typed_and_located(converted):
    nancy = converted("vrml/nancy_3name3d_v1.2b.wrl")
    assert [d.code for d in nancy.diagnostics] == ["hanim/segment-name"]
    assert str(nancy.diagnostics[0]) == ("segment DEF hanim_c7 is named 'l1'; the name field "
                                         "is used (it hangs from vl1)")
    joe = converted("vrml/freewrl_hanim/joe_1.1.wrl")  # its BParts/*.wrl Inlines are missing
    missing = [d for d in joe.diagnostics if d.code == "vrml/not-loaded"]
    assert missing and all(d.file.endswith("joe_1.1.wrl") and d.line > 0 for d in missing)
    assert any(d.code == "hanim/inline-missing" for d in joe.diagnostics)


def test_a_bvh_clip_ends_with_its_mapping_note(data_file):
    import snhc

    clip = snhc.open_motion(data_file("bvh/cmu_walk.bvh"))
    note = clip.diagnostics[-1]
    assert (note.code, note.severity, note.file) == ("bvh/mapping", "note", clip.source)
    assert note.message.startswith("CMU/Daz names: 19 joints mapped (hip->HumanoidRoot")


def test_import_bvh_keeps_the_warnings_of_the_body_it_loaded(data_file):
    import snhc

    nancy = data_file("vrml/nancy_3name3d_v1.2b.wrl")
    clip = snhc.import_bvh(data_file("bvh/cmu_walk.bvh"), nancy)  # a spec: loaded there
    assert [d.code for d in clip.diagnostics] == ["hanim/segment-name", "bvh/mapping"]
    body = snhc.load_body(nancy)  # loaded by the caller, who has its diagnostics already
    assert [d.code for d in snhc.import_bvh(data_file("bvh/cmu_walk.bvh"),
                                            body).diagnostics] == ["bvh/mapping"]


@pytest.mark.parametrize(("declared", "codes"), [(2, ["bap/header-count"]), (1, [])])
def test_a_bap_clip_names_its_file(tmp_path, declared, codes):
    import snhc

    path = tmp_path / "x.bap"
    path.write_text(f"3.1 x 25 {declared}\n" + "0 " * 185 + "0\n0\n")  # one frame
    found = snhc.read_bap(path).diagnostics
    assert [d.code for d in found] == codes and all(d.file == str(path) for d in found)
