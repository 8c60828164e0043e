"""The ECS: component stores, all-of queries in creation order, ordered systems."""

from __future__ import annotations

from dataclasses import dataclass

from snhc.engine.ecs import World


@dataclass
class Position:
    x: float


@dataclass
class Velocity:
    dx: float


@dataclass
class Tag:
    name: str


def test_query_returns_only_entities_with_every_component_in_creation_order():
    world = World()
    a = world.create(Position(0.0), Velocity(1.0))
    b = world.create(Position(5.0))
    c = world.create(Velocity(2.0), Position(9.0), Tag("c"))
    assert [e for e, _, _ in world.query(Position, Velocity)] == [a, c]
    assert [p.x for _, p in world.query(Position)] == [0.0, 5.0, 9.0]
    assert list(world.query(Tag, Position)) == [(c, world.get(c, Tag), world.get(c, Position))]
    assert b not in [e for e, _ in world.query(Velocity)]


def test_add_replaces_remove_and_destroy():
    world = World()
    e = world.create(Position(1.0))
    world.add(e, Position(2.0))
    assert world.get(e, Position).x == 2.0 and world.count(Position) == 1
    world.add(e, Tag("t"))
    world.remove(e, Tag)
    assert not world.has(e, Tag) and world.has(e, Position)
    world.destroy(e)
    assert world.entities() == [] and list(world.query(Position)) == []


def test_single_and_missing_types():
    world = World()
    assert world.single(Tag) is None
    assert list(world.query(Tag)) == []
    world.create(Tag("camera"))
    assert world.single(Tag).name == "camera"


def test_systems_run_in_order_with_the_scene_time():
    world = World()
    e = world.create(Position(0.0), Velocity(2.0))
    calls = []

    class Move:
        def update(self, world, t):
            for _, p, v in world.query(Position, Velocity):
                p.x = v.dx * t
            calls.append("move")

    class Check:
        def update(self, world, t):
            calls.append(("check", world.get(e, Position).x))

    world.systems += [Move(), Check()]
    world.update(1.5)
    assert calls == ["move", ("check", 3.0)]


def test_a_query_is_kept_until_the_world_changes():
    world = World()
    a = world.create(Position(0.0), Velocity(1.0))
    first = world.query(Position, Velocity)
    assert world.query(Position, Velocity) is first  # not looked up and sorted again
    version = world.version
    b = world.create(Position(1.0), Velocity(2.0))
    assert world.version > version
    assert [e for e, _, _ in world.query(Position, Velocity)] == [a, b]
    replaced = Position(7.0)
    world.add(a, replaced)  # replacing a component is a change too
    assert world.query(Position, Velocity)[0][1] is replaced
    world.remove(b, Velocity)
    assert [e for e, _, _ in world.query(Position, Velocity)] == [a]
    version = world.version
    world.remove(b, Velocity)  # nothing to remove: no change
    assert world.version == version
    world.destroy(a)
    assert world.query(Position, Velocity) == ()
    assert first == ((a, first[0][1], first[0][2]),)  # an old answer is a snapshot, left alone
