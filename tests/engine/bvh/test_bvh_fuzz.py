"""Mutated, truncated and random BVH text derived from the real files: the reader returns a Bvh
or raises a ParseError naming the file and a line of it, and the import of what it returns
ends in a clip or a one-line SnhcError. Nothing else, and never a hang.

(glTF/VRM input gets its fuzzer with the avatar loader, branch `avatars`: not here yet.)
"""

from __future__ import annotations

import random
import re
import warnings

import mutations
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mutations import deadline

from snhc import load_body
from snhc.content.errors import ParseError, SnhcError
from snhc.engine.bvh.reader import Bvh, parse_bvh
from snhc.engine.bvh.retarget import retarget

HANG = 60.0  # seconds a parse or an import may take before it counts as a hang (a limit)
SOURCES = ["bvh/cmu_walk.bvh", "bvh/karate.bvh"]
TOKENS = ["{", "}", "ROOT", "JOINT", "End", "Site", "OFFSET", "CHANNELS", "6", "3", "0", "-1",
          "Xposition", "Zrotation", "Yrotation", "MOTION", "Frames:", "Frame Time:", "\n",
          "\t", " ", "1e999", "nan", "-0", "0x1", "1e-300", "\ufeff", "\r", "\x00", "\x1b[2J",
          "hip", "Hips", "l_hip", "HumanoidRoot", "99999999", ":", "#"]

NAMES = ["hip", "Hips", "l_hip", "HumanoidRoot", "LeftHip", "mixamorig:Head", "neck", "a" * 300,
         "l\x1b]0;t\x07hip", "\u00e9t\u00e9", "Zrotation", "ROOT"]


def check(text: str, name: str = "fuzz.bvh") -> Bvh | None:
    """Parse: the Bvh, or None after a ParseError that names the file and one of its lines."""
    lines = len(re.split(r"\r\n|\r|\n", text))
    try:
        with deadline(HANG), warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)  # no numpy overflow chatter either
            bvh = parse_bvh(text, name)
    except ParseError as exc:
        assert exc.file == name and 1 <= exc.line <= lines, (exc, text[:300])
        return None
    assert bvh.num_frames >= 1 and bvh.motion.shape[1] == sum(len(j.channels)
                                                              for j in bvh.joints)
    assert all(-1 <= j.parent < i for i, j in enumerate(bvh.joints))
    assert all(j.name.isprintable() for j in bvh.joints)
    return bvh


def imports(bvh: Bvh, body) -> None:
    """Retarget: a clip, or a one-line SnhcError (names nothing snhc knows, too long, ...)."""
    try:
        with deadline(HANG), warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            clip = retarget(bvh, body).clip
    except SnhcError as exc:
        assert "\n" not in str(exc), exc
        return
    assert clip.num_frames == bvh.num_frames and clip.values.shape[1] == 296


def mutate(rng: random.Random, text: str) -> str:
    return mutations.mutate(rng, text, TOKENS)


def tweak(rng: random.Random, text: str) -> str:
    """One to three whitespace-separated words replaced: a number, a name, a keyword."""
    words = [m.span() for m in re.finditer(r"\S+", text)]
    for _ in range(rng.randint(1, 3)):
        i, j = rng.choice(words)
        if rng.random() < 0.2:
            new = rng.choice(TOKENS)
        elif re.fullmatch(r"[-+.\deE]+", text[i:j]):  # a number: another one
            new = rng.choice([f"{rng.uniform(-400, 400):.4g}", "1e300", "-0", "7"])
        else:  # a name or a keyword: a name
            new = rng.choice(NAMES)
        text = text[:i] + new + text[j:]
        words = [m.span() for m in re.finditer(r"\S+", text)]
    return text


def short(source: str, frames: int) -> str:
    """The file with its first `frames` motion rows only (and its Frames: line as it was)."""
    head, _, motion = source.partition("MOTION")
    return head + "MOTION" + "\n".join(motion.split("\n")[: 3 + frames]) + "\n"


@pytest.fixture(scope="module")
def sources(shared_data) -> list[str]:
    return [short((shared_data / s).read_text(), 4) for s in SOURCES]


@pytest.mark.slow
def test_seeded_mutations_of_real_files(sources):
    rng = random.Random(20261222)
    body = load_body(None)
    outcomes = {"bvh": 0, "error": 0, "imported": 0}
    for case in range(2000):
        source = rng.choice(sources)
        at = source.index("MOTION")
        pick = rng.random()
        if pick < 0.6:  # words changed: a name, a number, a keyword
            text = tweak(rng, source)
        elif pick < 0.8:  # the skeleton's text cut and moved about, the motion as it is
            text = mutate(rng, source[:at]) + source[at:]
        else:
            text = mutate(rng, source)
        bvh = check(text)
        if bvh is None:
            outcomes["error"] += 1
            continue
        outcomes["bvh"] += 1
        if case % 4 == 0:  # the import costs tens of milliseconds: a share of them
            imports(bvh, body)
            outcomes["imported"] += 1
    assert outcomes["error"] > 1000 and outcomes["bvh"] > 200 and outcomes["imported"] > 40, \
        outcomes


def test_every_truncation_of_the_hierarchy(sources):
    source = sources[1]
    for cut in range(0, source.index("MOTION") + 60, 23):
        check(source[:cut], "cut.bvh")


@settings(max_examples=300, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@pytest.mark.slow
@given(st.lists(st.sampled_from(TOKENS), max_size=80))
def test_random_token_soup(tokens):
    check("HIERARCHY\n" + " ".join(tokens))
    check("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n}\nMOTION\n"
          + " ".join(tokens))


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.text(max_size=300))
def test_random_text(text):
    check(text)
    check("HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n" + text)
