"""The real-time player on the built-in avatar and demo: keys drive the clock, the status line."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

import pytest

from snhc.content.pack import DEFAULT_PACK, load_pack
from snhc.engine.clock import Clock, ManualTime
from snhc.engine.engine import Engine
from snhc.engine.player import Player, status_line
from snhc.engine.sources.bapfile import BapFileSource
from snhc.engine.sources.live import LiveSource

DEMO_BAP = Path(str(files("snhc.content") / "default" / "demo.bap"))


@pytest.fixture(scope="module")
def avatar():
    return load_pack(DEFAULT_PACK)


def test_player_keys_drive_the_clock(avatar):
    engine = Engine()
    engine.add_character(avatar, BapFileSource(DEMO_BAP))
    frames = engine.frames
    wall = ManualTime()
    player = Player(engine, engine.make_clock(now=wall), "demo.bap", now=wall)
    assert engine.clock is player.clock and player.clock.frames == frames > 2
    player.frame()
    player.on_key("space")
    assert player.clock.paused
    player.on_key("right")
    player.on_key("right")
    assert player.clock.frame == 2
    player.on_key("left")
    assert player.clock.frame == 1
    player.on_key("]")
    assert player.clock.speed == 2.0
    player.on_key("[")
    player.on_key("[")
    assert player.clock.speed == 0.5
    player.on_key("l")
    assert player.clock.loop
    player.on_key("home")
    assert player.clock.frame == 0
    wall.advance(1 / 60)
    line = player.frame()
    assert "demo.bap" in line and f"frame 0/{frames}" in line and " 0.5x " in line
    player.on_key("escape")
    assert not player.running and player.quit_reason == "escape"


def test_n_asks_every_source_for_a_neutral_recalibration(avatar):
    class Calibrated(LiveSource):
        calls = 0

        def recalibrate(self) -> None:
            self.calls += 1

    live = Calibrated(fps=25.0, name="camera")
    engine = Engine()
    engine.add_character(avatar, live)
    engine.add_character(avatar, BapFileSource(DEMO_BAP))  # a file: the base class's no-op
    player = Player(engine, engine.make_clock(now=ManualTime()), "camera")
    player.on_key("n")
    assert live.calls == 1 and player.running


def test_status_line_shows_file_frame_time_speed_fps():
    clock = Clock(30.0, 59, now=ManualTime())
    clock.seek_frame(12)
    clock.pause()
    line = status_line("applause.bap", clock, 59.9)
    assert line == "applause.bap  frame 12/59  0.40s  1x  60 fps paused"
    # a file whose frames start at 639 (Wallflower's tracked part): its own numbers
    assert status_line("moved.bap", clock, 59.9, first=639).startswith(
        "moved.bap  frame 651 of 639-697  0.40s")
