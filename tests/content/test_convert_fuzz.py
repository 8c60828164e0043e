"""Mutated real models through the whole conversion (parse and extract): the result is a body
or a located ParseError (or another SnhcError, e.g. "no humanoid"), never a numpy or Python
exception. Numbers are the target here: the parser's own fuzz tests cover the syntax."""

from __future__ import annotations

import random
import re
import warnings

import numpy as np
import pytest

from snhc.content.errors import ParseError, SnhcError
from snhc.content.hanim import extract
from snhc.content.vrml import parse_string

SOURCES = ["vrml/nancy_3name3d_v1.2b.wrl", "vrml/freewrl_hanim/decompressed/dork-proto.wrl",
           "x3d/BoxMan.x3d"]
# Values that break naive arithmetic: zero scales, overflow, underflow; bad indices.
FLOATS = ["0", "-0", "1e30", "-1e38", "3.4e38", "1e300", "1e-300", "1e308", "0.5"]
INTEGERS = ["-1", "-2", "0", "7", "999999999", "9223372036854775807"]
_NUMBER = re.compile(r"(?<![\w.])-?\d+\.?\d*(?:e-?\d+)?(?![\w.])")


def mutate_numbers(rng: random.Random, text: str) -> str:
    spans = [m.span() for m in _NUMBER.finditer(text)]
    for start, end in sorted(rng.sample(spans, rng.randint(1, 12)), reverse=True):
        integer = not any(c in text[start:end] for c in ".e")  # a coordIndex entry, maybe
        text = text[:start] + rng.choice(INTEGERS if integer else FLOATS) + text[end:]
    return text


@pytest.mark.slow
def test_mutated_numbers_in_real_models_convert_or_fail_cleanly(shared_data):
    rng = random.Random(1213)
    texts = [(s, (shared_data / s).read_text("utf-8")) for s in SOURCES]
    outcomes = {"body": 0, "error": 0}
    for _ in range(40):
        rel, text = rng.choice(texts)
        name = "fuzz" + rel[rel.rindex("."):]
        mutated = mutate_numbers(rng, text)
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # no numpy RuntimeWarning reaches the user either
            try:
                body = extract(parse_string(mutated, name)).body
            except ParseError as exc:
                assert exc.file == name and exc.line >= 1 and exc.column >= 1, exc
                outcomes["error"] += 1
                continue
            except SnhcError:
                outcomes["error"] += 1
                continue
        for seg in body.segments:
            assert np.isfinite(seg.positions).all() and np.isfinite(seg.normals).all()
        assert np.isfinite(body.centers).all()
        outcomes["body"] += 1
    assert outcomes["body"] > 20 and outcomes["error"] > 2, outcomes
