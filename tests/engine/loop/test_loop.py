"""The one engine loop: the order of a turn, who ends the run, what always happens at the end."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

import pytest

from snhc.content.pack import DEFAULT_PACK, load_pack
from snhc.engine.engine import Engine
from snhc.engine.loop import Backend, Frame, FrameTimer, Timer, run
from snhc.engine.sources.bapfile import BapFileSource

DEMO_BAP = Path(str(files("snhc.content") / "default" / "demo.bap"))


class Recording(Backend):
    """A backend that notes every call, and closes after `close_after` frames if asked."""

    def __init__(self, log: list, close_after: int | None = None) -> None:
        self.log, self.close_after, self.shown = log, close_after, 0

    def attach(self, engine: Engine) -> None:
        self.log.append("attach")

    @property
    def closing(self) -> bool:
        if self.close_after is not None and self.shown >= self.close_after:
            self.reason = "closed by the backend"
            return True
        return False

    def poll(self) -> None:
        self.log.append("poll")

    def present(self, frame: Frame) -> None:
        self.shown += 1
        self.log.append(("present", frame.index, frame.time))

    def finish(self) -> None:
        self.log.append("finish")

    def close(self) -> None:
        self.log.append("close")


class Sources(BapFileSource):
    """The demo clip, noting when the engine starts and closes its sources."""

    def __init__(self, log: list) -> None:
        super().__init__(DEMO_BAP)
        self.log = log

    def start(self) -> None:
        self.log.append("start")

    def close(self) -> None:
        self.log.append("sources closed")


@pytest.fixture
def scene():
    log: list = []
    engine = Engine()
    engine.add_character(load_pack(DEFAULT_PACK), Sources(log))
    real = engine.update
    engine.update = lambda t: (log.append(("update", t)), real(t))  # type: ignore[method-assign]
    return engine, log


def test_a_turn_polls_then_updates_then_presents_and_the_timer_ends_the_run(scene):
    engine, log = scene
    reason = run(engine, Recording(log), FrameTimer(range(3, 5), engine.fps))
    fps = engine.fps
    assert reason == "end"
    assert log == ["attach", "start",
                   "poll", ("update", 3 / fps), ("present", 3, 3 / fps),
                   "poll", ("update", 4 / fps), ("present", 4, 4 / fps),
                   "poll", "finish", "sources closed", "close"]


def test_a_backend_that_closes_ends_the_run_with_its_reason(scene):
    engine, log = scene
    reason = run(engine, Recording(log, close_after=2), FrameTimer(range(10), engine.fps))
    assert reason == "closed by the backend"
    assert sum(1 for e in log if e[0] == "present") == 2 and log[-3:] == [
        "finish", "sources closed", "close"]


def test_ctrl_c_skips_finish_but_closes_the_sources_and_the_backend(scene):
    engine, log = scene

    class Interrupted(Timer):
        def next_frame(self) -> Frame | None:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run(engine, Recording(log), Interrupted())
    assert "finish" not in log and log[-2:] == ["sources closed", "close"]


def test_a_backend_with_a_renderer_is_framed_by_the_one_rule(ctx):
    """`Backend.attach` frames a scene without a camera as `Engine.frame_camera` does (the
    window's framing is the headless one: same camera, the floor under every character)."""
    from snhc.engine.render.renderer import Renderer

    class Drawn(Backend):
        def __init__(self, renderer: Renderer) -> None:
            self.renderer, self.camera = renderer, "three-quarter"

        def present(self, frame: Frame) -> None:
            pass

    body = load_pack(DEFAULT_PACK)
    scenes = []
    for _ in range(2):
        engine = Engine(Renderer(ctx, (320, 200)))
        engine.add_lineup(body, [(BapFileSource(DEMO_BAP), 0.0), (BapFileSource(DEMO_BAP), 0.8)])
        scenes.append(engine)
    Drawn(scenes[0].renderer).attach(scenes[0])
    scenes[1].frame_camera("three-quarter", aspect=320 / 200)
    a, b = (e.camera for e in scenes)
    assert a is not None and b is not None
    assert (a.yaw, a.pitch, a.distance, a.aspect) == (b.yaw, b.pitch, b.distance, b.aspect)
    assert tuple(a.target) == tuple(b.target)
    assert scenes[0].renderer.floor == scenes[1].renderer.floor
    for engine in scenes:
        engine.renderer.release()
