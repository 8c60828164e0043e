"""Mutated BDP files: the reader returns a Body or raises a ParseError naming a line of the
file, nothing else (no numpy or Python exception, no lone surrogate in a name)."""

from __future__ import annotations

import random
import warnings

import pytest
from test_bdp import sample_body

from snhc.content.bdp import dumps, loads
from snhc.content.errors import ParseError

TOKENS = ["\n", " ", "-1", "0", "7", "1e999", "nan", "3.4e39", '"', "\\ud800", "\\u001b",
          "segment", "joints 3", "end", "#", "\t", "0x1", "1.5", "\ufeff", "positions"]


def mutate(rng: random.Random, text: str) -> str:
    for _ in range(rng.randint(1, 3)):
        i = rng.randrange(len(text) + 1)
        j = min(len(text), i + rng.randint(0, 30))
        op = rng.randrange(5)
        if op == 0:
            text = text[:i]
        elif op == 1:
            text = text[:i] + text[j:]
        elif op == 2:
            text = text[:i] + rng.choice(TOKENS) + text[i:]
        elif op == 3:
            text = text[:i] + text[i:j] * rng.randint(2, 3) + text[j:]
        else:
            text = text[:i] + chr(rng.randrange(1, 0x3000)) + text[i + 1:]
    return text


@pytest.mark.slow
def test_mutated_bdp_files_load_or_fail_on_a_line():
    rng = random.Random(20261217)
    source = dumps(sample_body())
    outcomes = {"body": 0, "error": 0}
    for _ in range(2000):
        text = mutate(rng, source)
        lines = text.count("\n") + 1
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                body = loads(text, "fuzz.bdp")
            except ParseError as exc:
                assert exc.file == "fuzz.bdp" and 1 <= exc.line <= lines, (exc, text)
                outcomes["error"] += 1
                continue
        assert all(-1 <= j.parent < i for i, j in enumerate(body.joints))
        for name in [body.name, *(j.name for j in body.joints)]:
            name.encode("utf-8")
        outcomes["body"] += 1
    assert outcomes["error"] > 1000 and outcomes["body"] > 50, outcomes
