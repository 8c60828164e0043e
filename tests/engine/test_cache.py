"""The identity cache: one value per live object, never handed to a stranger at its address."""

from __future__ import annotations

from snhc.content.pack import DEFAULT_PACK, load_pack
from snhc.engine.cache import IdentityCache
from snhc.engine.engine import Engine
from snhc.engine.scene import Animation
from snhc.engine.sources.live import LiveSource


class Key:
    def __init__(self, name: str) -> None:
        self.name = name

    def __eq__(self, other: object) -> bool:  # equal by value, like the Body dataclass
        return isinstance(other, Key) and other.name == self.name

    __hash__ = None  # type: ignore[assignment]  # unhashable, like the Body dataclass


def test_one_value_per_object_by_identity_not_equality():
    cache: IdentityCache[Key, list[str]] = IdentityCache()
    a, b = Key("x"), Key("x")
    made = cache.get(a, lambda k: [k.name])
    assert cache.get(a, lambda k: ["again"]) is made
    assert cache.get(b, lambda k: ["b"]) == ["b"]  # equal, but another object
    assert len(cache) == 2


def test_an_entry_goes_with_its_object_and_its_address_is_not_inherited():
    cache: IdentityCache[Key, str] = IdentityCache()
    for i in range(200):  # freed objects' addresses get reused: none may see an old value
        key = Key(str(i))
        assert cache.get(key, lambda k: k.name) == key.name
        del key  # the last reference: CPython frees it (and calls the weakref back) now
        assert len(cache) == 0 and not cache._entries


def test_the_engine_builds_one_graph_per_body_and_one_sampler_per_source_and_body():
    first, second = load_pack(DEFAULT_PACK), load_pack(DEFAULT_PACK)
    live = LiveSource()
    engine = Engine()
    assert engine.graph_for(first) is engine.graph_for(first)
    assert engine.graph_for(second) is not engine.graph_for(first)  # equal bodies, two graphs
    a, b = engine.add_character(first, live), engine.add_character(first, live)
    c = engine.add_character(second, live)
    samplers = [engine.world.get(e, Animation).sampler for e in (a, b, c)]
    assert samplers[0] is samplers[1] and samplers[2] is not samplers[0]
