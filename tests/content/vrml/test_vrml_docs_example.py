"""The worked example of docs/vrml-parser.md holds, in both encodings."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from snhc.content.vrml import Route, parse_string

DOC = Path(__file__).resolve().parents[3] / "docs" / "vrml-parser.md"


def block(lang: str) -> str:
    return re.search(rf"```{lang}\n(.*?)```", DOC.read_text(), re.S).group(1)


@pytest.mark.parametrize("lang, name", [("vrml", "<string>"), ("xml", "ex.x3d")])
def test_documented_example(lang, name):
    scene = parse_string(block(lang), name)
    assert scene.diagnostics == []
    hip, timer = scene.roots
    assert (hip.type, hip.def_name, timer.type, timer.fields["loop"]) == (
        "Joint", "hip", "TimeSensor", True)
    assert hip.fields["name"] == "l_hip" and set(hip.fields) == {"name", "children"}
    shape = hip.fields["children"][0]
    assert shape.fields["geometry"].fields["radius"] == 0.1
    transform = hip.body[0]
    assert transform.type == "Transform" and transform.fields["children"] is hip.fields[
        "children"]
    assert transform.fields["scale"] == (1.0, 1.0, 1.0)
    (route,) = scene.routes
    assert (route.from_node, route.from_field, route.to_node, route.to_field) == (
        "T", "fraction_changed", "hip", "set_name")
    if lang == "vrml":
        assert hip.loc == ("<string>", 4, 9) and timer.loc == ("<string>", 5, 7)
        assert route == Route("T", "fraction_changed", "hip", "set_name", ("<string>", 6, 1))
