"""A cache keyed by object identity that forgets an entry when its key object dies.

The engine derives things from bodies and sources (a joint graph, a GPU mesh, a bound
sampler) once and shares them. Bodies are unhashable dataclasses, so a dict cannot key them
by value; keying by `id()` alone breaks once the object is freed and a new one reuses its
address (it would get the old one's mesh). Here every entry holds a weak reference to its key:
a lookup checks that the reference still names that very object, and the entry goes when the
object does. The cache never keeps a key alive.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from typing import Generic, TypeVar

K = TypeVar("K")
V = TypeVar("V")


class IdentityCache(Generic[K, V]):
    """`get(key, make)`: `make(key)` computed once per live key object (by `is`, not `==`)."""

    def __init__(self) -> None:
        self._entries: dict[int, tuple[weakref.ref[K], V]] = {}

    def get(self, key: K, make: Callable[[K], V]) -> V:
        entry = self._entries.get(id(key))
        if entry is not None and entry[0]() is key:
            return entry[1]
        value = make(key)
        self._entries[id(key)] = (weakref.ref(key, self._forget(id(key))), value)
        return value

    def __len__(self) -> int:
        return sum(1 for ref, _ in self._entries.values() if ref() is not None)

    def _forget(self, key_id: int) -> Callable[[weakref.ref[K]], None]:
        def forget(ref: weakref.ref[K]) -> None:
            entry = self._entries.get(key_id)
            if entry is not None and entry[0] is ref:  # not a newer entry at the same address
                del self._entries[key_id]

        return forget
