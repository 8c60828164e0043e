"""A small entity-component-system: entities are ints, components are plain objects by type.

Why not esper: the scene needs only typed component stores, an all-of query and ordered
systems; the hot work (sampling, forward kinematics) is batched in numpy per system, not per
entity call, so a library's per-entity dispatch would buy nothing. This module is that much
and no more, with no dependency.

Like esper's `get_components`, a query's answer is kept until the world changes: the systems
ask the same questions every frame, and a scene changes far less often than it plays.
`version` counts the changes, so a system can keep what it derived from the scene (its
batches, say) for as long as the version stays the same.
"""

from __future__ import annotations

from typing import Any, Protocol, TypeVar, overload

T = TypeVar("T")
A = TypeVar("A")
B = TypeVar("B")
C = TypeVar("C")
Entity = int


class System(Protocol):
    def update(self, world: World, t: float) -> None: ...


class World:
    """Entities with at most one component per type, and the systems that run over them."""

    def __init__(self) -> None:
        self._stores: dict[type, dict[Entity, Any]] = {}
        self._next = 0
        self._queries: dict[tuple[type, ...], tuple[tuple[Any, ...], ...]] = {}
        self.version = 0  # bumped by every change to which entity holds which component
        self.systems: list[System] = []

    # -- entities and components ---------------------------------------------------------
    def create(self, *components: object) -> Entity:
        entity = self._next
        self._next += 1
        for c in components:
            self.add(entity, c)
        return entity

    def add(self, entity: Entity, component: object) -> None:
        """Give the entity this component (replacing one of the same type)."""
        self._stores.setdefault(type(component), {})[entity] = component
        self._changed()

    def get(self, entity: Entity, ctype: type[T]) -> T:
        return self._stores[ctype][entity]

    def has(self, entity: Entity, ctype: type) -> bool:
        return entity in self._stores.get(ctype, {})

    def remove(self, entity: Entity, ctype: type) -> None:
        if self._stores.get(ctype, {}).pop(entity, None) is not None:
            self._changed()

    def destroy(self, entity: Entity) -> None:
        for store in self._stores.values():
            store.pop(entity, None)
        self._changed()

    def entities(self) -> list[Entity]:
        return sorted({e for store in self._stores.values() for e in store})

    def _changed(self) -> None:
        self._queries.clear()
        self.version += 1

    # -- queries -------------------------------------------------------------------------
    @overload
    def query(self, a: type[A], /) -> tuple[tuple[Entity, A], ...]: ...
    @overload
    def query(self, a: type[A], b: type[B], /) -> tuple[tuple[Entity, A, B], ...]: ...
    @overload
    def query(self, a: type[A], b: type[B], c: type[C], /) -> tuple[tuple[Entity, A, B, C], ...]:
        ...

    def query(self, *ctypes: type) -> tuple[tuple[Any, ...], ...]:
        """(entity, component, ...) for every entity holding all of `ctypes`, in creation order.
        Sorted once and kept until the world changes; a later change makes a new snapshot."""
        found = self._queries.get(ctypes)
        if found is None:
            stores = [self._stores.get(c, {}) for c in ctypes]
            smallest = min(stores, key=len)
            common = set(smallest)
            for s in stores:
                if s is not smallest:
                    common &= s.keys()
            found = tuple((entity, *[s[entity] for s in stores]) for entity in sorted(common))
            self._queries[ctypes] = found
        return found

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
