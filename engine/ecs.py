"""A small entity-component-system: entities are ints, components are plain objects by type.

Why not esper: the scene needs only typed component stores, an all-of query and ordered
systems; the hot work (sampling, forward kinematics) is batched in numpy per system, not per
entity call, so a library's per-entity dispatch would buy nothing. This module is that much
and no more, with no dependency.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, Protocol, TypeVar

T = TypeVar("T")
Entity = int


class System(Protocol):
    def update(self, world: World, t: float) -> None: ...


class World:
    """Entities with at most one component per type, and the systems that run over them."""

    def __init__(self) -> None:
        self._stores: dict[type, dict[Entity, Any]] = {}
        self._next = 0
        self.systems: list[System] = []

    # -- entities and components ---------------------------------------------------------
    def create(self, *components: object) -> Entity:
        entity = self._next
        self._next += 1
        for c in components:
            self.add(entity, c)
        return entity

    def add(self, entity: Entity, component: object) -> None:
        self._stores.setdefault(type(component), {})[entity] = component

    def get(self, entity: Entity, ctype: type[T]) -> T:
        return self._stores[ctype][entity]

    def has(self, entity: Entity, ctype: type) -> bool:
        return entity in self._stores.get(ctype, {})

    def remove(self, entity: Entity, ctype: type) -> None:
        self._stores.get(ctype, {}).pop(entity, None)

    def destroy(self, entity: Entity) -> None:
        for store in self._stores.values():
            store.pop(entity, None)

    def entities(self) -> list[Entity]:
        return sorted({e for store in self._stores.values() for e in store})

    def query(self, *ctypes: type) -> Iterator[tuple]:
        """(entity, component, ...) for every entity holding all of `ctypes`, in creation order."""
        stores = [self._stores.get(c, {}) for c in ctypes]
        smallest = min(stores, key=len)
        common = set(smallest)
        for s in stores:
            if s is not smallest:
                common &= s.keys()
        for entity in sorted(common):
            yield (entity, *[s[entity] for s in stores])

    def single(self, ctype: type[T]) -> T | None:
        """The one component of this type (the camera, say), or None if there is none."""
        store = self._stores.get(ctype, {})
        return store[min(store)] if store else None

    def count(self, ctype: type) -> int:
        return len(self._stores.get(ctype, {}))

    # -- systems -------------------------------------------------------------------------
    def update(self, t: float) -> None:
        """Run every system once, in order, for scene time t."""
        for system in self.systems:
            system.update(self, t)
