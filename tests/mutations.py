"""What the fuzzers share: text mutations of a real file, and a deadline against a hang.

`mutate(rng, text, tokens)` applies one to three of: truncate, delete a span, insert a token,
repeat a span, replace a character, move a span (spans up to 40 characters). Importable from
any test (pytest puts this folder on the path for tests/conftest.py).
"""

from __future__ import annotations

import random
import signal
from collections.abc import Iterator, Sequence
from contextlib import contextmanager


class Hang(Exception):
    pass


@contextmanager
def deadline(seconds: float) -> Iterator[None]:
    """Raise Hang in the block after `seconds` (SIGALRM: the main thread only)."""
    def expire(signum, frame):
        raise Hang(f"no answer after {seconds} s")

    old = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def mutate(rng: random.Random, text: str, tokens: Sequence[str]) -> str:
    for _ in range(rng.randint(1, 3)):
        i = rng.randrange(len(text) + 1)
        j = min(len(text), i + rng.randint(0, 40))
        op = rng.randrange(6)
        if op == 0:
            text = text[:i]  # truncate
        elif op == 1:
            text = text[:i] + text[j:]  # delete a span
        elif op == 2:
            text = text[:i] + rng.choice(tokens) + text[i:]  # insert a token
        elif op == 3:
            text = text[:i] + text[i:j] * rng.randint(2, 4) + text[j:]  # repeat a span
        elif op == 4:
            text = text[:i] + chr(rng.randrange(1, 0x3000)) + text[i + 1:]  # replace a char
        else:
            k = rng.randrange(len(text) + 1)  # move a span elsewhere
            piece, rest = text[i:j], text[:i] + text[j:]
            text = rest[:k] + piece + rest[k:]
    return text
