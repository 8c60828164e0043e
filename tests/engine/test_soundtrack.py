"""The soundtrack follows the clock: on a recording fake player, then through real OpenAL.

The real test plays a chirp (300 Hz rising 400 Hz a second, so a pitch names a position in the
sound) through OpenAL Soft's wave-file backend, pauses, resumes and seeks the clock, and reads
what came out of the "speaker".
"""

from __future__ import annotations

import os
import shutil
import struct
import subprocess
import sys
import wave
from ctypes.util import find_library
from pathlib import Path

import numpy as np
import pytest

from snhc.content.errors import SourceError
from snhc.engine.clock import Clock, ManualTime
from snhc.engine.soundtrack import Soundtrack, audio_driver_name, open_soundtrack


class FakePlayer:
    """Records what the soundtrack asks of a pyglet player."""

    def __init__(self) -> None:
        self.time, self.pitch, self.playing = 0.0, 1.0, False
        self.calls: list[tuple[str, float]] = []

    def play(self) -> None:
        self.playing = True
        self.calls.append(("play", 0.0))

    def pause(self) -> None:
        self.playing = False
        self.calls.append(("pause", 0.0))

    def seek(self, timestamp: float) -> None:
        self.calls.append(("seek", timestamp))

    def delete(self) -> None:
        self.calls.append(("delete", 0.0))


def rig(duration: float = 2.0, frames: int = 50):
    wall = ManualTime()
    clock = Clock(25.0, frames, now=wall)
    player = FakePlayer()
    return wall, clock, player, Soundtrack(player, duration, now=wall)


def play_for(seconds: float, wall: ManualTime, clock: Clock, track: Soundtrack) -> None:
    for _ in range(round(seconds * 60)):  # a 60 Hz display
        wall.advance(1 / 60)
        clock.tick()
        track.follow(clock)


def test_plays_with_the_clock_and_pauses_with_it_without_seeking():
    wall, clock, player, track = rig()
    track.follow(clock)
    play_for(0.5, wall, clock, track)
    assert player.calls == [("seek", 0.0), ("play", 0.0)]
    assert track.position == pytest.approx(0.5)
    clock.pause()
    play_for(0.3, wall, clock, track)
    assert player.calls[-1] == ("pause", 0.0) and not player.playing
    clock.resume()
    play_for(0.3, wall, clock, track)
    assert player.calls[-2:] == [("seek", pytest.approx(0.5 + 1 / 60)), ("play", 0.0)]
    assert player.playing and track.seeks == 0  # the only seeks were the starts
    assert track.position == pytest.approx(clock.time)


def test_steps_restart_and_loop_wraps_seek_the_sound():
    wall, clock, player, track = rig(duration=2.0, frames=50)  # clip and sound both 2 s
    track.follow(clock)
    play_for(0.2, wall, clock, track)  # at frame 5
    clock.step(5)  # paused on frame 10
    track.follow(clock)
    assert player.calls[-2:] == [("seek", pytest.approx(10 / 25)), ("pause", 0.0)]
    clock.restart()
    clock.set_loop(True)
    clock.resume()
    track.follow(clock)
    assert player.calls[-2:] == [("seek", 0.0), ("play", 0.0)]
    before = len(player.calls)
    play_for(2.1, wall, clock, track)  # the clip wraps at 2 s, and the sound with it
    seeks = [t for call, t in player.calls[before:] if call == "seek"]
    assert len(seeks) == 1 and seeks[0] < 2 / 60 and player.playing
    assert track.position == pytest.approx(clock.time)


def test_speed_sets_the_pitch_and_keeps_the_sound_in_step():
    wall, clock, player, track = rig()
    clock.set_speed(2.0)
    track.follow(clock)
    play_for(0.5, wall, clock, track)
    assert player.pitch == 2.0 and track.seeks == 0
    assert track.position == pytest.approx(1.0) and clock.time == pytest.approx(1.0)


def test_a_sound_shorter_than_the_clip_stops_at_its_end():
    wall, clock, player, track = rig(duration=0.5, frames=50)
    track.follow(clock)
    play_for(0.8, wall, clock, track)
    assert not player.playing and track.seeks == 0
    clock.restart()
    play_for(0.1, wall, clock, track)
    assert player.playing and player.calls[-2:] == [("seek", pytest.approx(1 / 60)), ("play", 0)]


def test_a_missing_or_broken_sound_file_is_a_source_error(tmp_path):
    with pytest.raises(SourceError, match="no such sound file"):
        open_soundtrack(tmp_path / "none.wav")
    bad = tmp_path / "bad.wav"
    bad.write_text("not a sound")
    with pytest.raises(SourceError, match="cannot decode"):
        open_soundtrack(bad)


def write_chirp(path: Path, seconds: float = 2.0, rate: int = 22050) -> None:
    t = np.arange(int(rate * seconds)) / rate
    x = 0.5 * np.sin(2 * np.pi * (300 * t + 200 * t * t))  # f(t) = 300 + 400 t Hz
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes((x * 32767).astype("<i2").tobytes())


def test_no_audio_device_gives_no_soundtrack_and_no_output(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("ALSOFT_DRIVERS", "none")  # hide any real device
    sound = tmp_path / "tone.wav"
    write_chirp(sound, 0.2)
    if audio_driver_name() is not None:
        pytest.skip(f"this machine has an audio output: {audio_driver_name()}")
    assert open_soundtrack(sound) is None
    assert capsys.readouterr().out == ""  # the library prints nothing: snhc play says it


PLAY = r"""
import sys, time
from snhc.engine.clock import Clock
from snhc.engine.soundtrack import open_soundtrack

clock = Clock(25.0, 50)
track = open_soundtrack(sys.argv[1])
assert track is not None, "no OpenAL device"

def run(seconds):
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        track.follow(clock)
        time.sleep(0.01)

clock.restart(); run(0.5); clock.pause(); paused = clock.time; wall = time.perf_counter()
run(0.3); clock.resume(); wall = time.perf_counter() - wall; run(0.3)
before = clock.time; clock.seek(1.5); run(0.3); clock.pause(); end = clock.time; run(0.2)
track.close()
print(paused, wall, before, end)
"""


def heard(path: Path, window: float = 0.02) -> list[list[tuple[float, float]]]:
    """What a 16-bit wave file plays: runs of (wall time, sound position read from the pitch),
    one run per stretch of sound played straight on (a pause or a seek ends a run)."""
    data = path.read_bytes()
    channels, rate = struct.unpack("<HI", data[data.index(b"fmt ") + 10:][:6])
    x = np.frombuffer(data[data.index(b"data") + 8:], "<i2")[::channels].astype(float)
    n = int(window * rate)
    runs: list[list[tuple[float, float]]] = [[]]
    for k in range(0, len(x) - n, n):
        s = x[k:k + n]
        quarters = np.sqrt(np.mean(s[: n // 4 * 4].reshape(4, -1) ** 2, axis=1))
        if quarters.min() < 8000:  # silent, or where the sound starts or stops
            continue
        up = np.flatnonzero((s[:-1] < 0) & (s[1:] >= 0))
        at = (rate * (len(up) - 1) / (up[-1] - up[0]) - 300) / 400, k / rate
        last = runs[-1][-1] if runs[-1] else None
        if last is not None and not (at[1] - last[0] < 1.5 * window
                                     and abs(at[0] - last[1] - window) < 0.03):
            runs.append([])
        runs[-1].append((at[1], at[0]))
    return [r for r in runs if len(r) >= 3]  # a window across a cut reads a wrong pitch


@pytest.mark.slow
def test_through_openal_the_speaker_follows_pause_resume_and_seek(tmp_path):
    if find_library("openal") is None:
        if os.environ.get("CI") == "true":
            pytest.fail("libopenal1 is missing (tools/setup.sh installs it)")
        pytest.skip("no libopenal: install libopenal1 (tools/setup.sh does)")
    sound, out = tmp_path / "chirp.wav", tmp_path / "speaker.wav"
    write_chirp(sound)
    conf = tmp_path / "alsoft.conf"
    conf.write_text("[general]\ndrivers = wave\nchannels = mono\nsample-type = int16\n"
                    f"frequency = 22050\n[wave]\nfile = {out}\n")
    env = {**os.environ, "ALSOFT_CONF": str(conf), "DISPLAY": "", "OMP_NUM_THREADS": "1"}
    done = subprocess.run([sys.executable, "-c", PLAY, str(sound)], env=env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    paused, pause_wall, before_seek, end = map(float, done.stdout.split())
    runs = heard(out)
    assert len(runs) == 3, runs  # played, paused, resumed, sought, stopped
    (first, resumed, sought), near = runs, 0.08
    assert first[0][1] == pytest.approx(0.0, abs=near)
    assert first[-1][1] == pytest.approx(paused, abs=near)
    assert resumed[0][0] - first[-1][0] == pytest.approx(pause_wall, abs=near)  # silence
    assert resumed[0][1] == pytest.approx(paused, abs=near)  # went on where it paused
    assert resumed[-1][1] == pytest.approx(before_seek, abs=near)
    assert sought[0][1] == pytest.approx(1.5, abs=near)
    assert sought[-1][1] == pytest.approx(end, abs=near)


def openal_wave_env(tmp_path: Path) -> tuple[dict[str, str], Path]:
    """An environment whose OpenAL 'speaker' is a wave file (OpenAL Soft's wave backend)."""
    out, conf = tmp_path / "speaker.wav", tmp_path / "alsoft.conf"
    conf.write_text("[general]\ndrivers = wave\nchannels = mono\nsample-type = int16\n"
                    f"frequency = 22050\n[wave]\nfile = {out}\n")
    return {**os.environ, "ALSOFT_CONF": str(conf), "OMP_NUM_THREADS": "1"}, out


@pytest.mark.slow
@pytest.mark.window
@pytest.mark.parametrize("device", [True, False])
def test_snhc_play_audio_in_a_window(tmp_path, device):
    from importlib.resources import files

    need = [t for t in ("xvfb-run",) if shutil.which(t) is None]
    if need or find_library("openal") is None:
        reason = "needs xvfb-run and libopenal1 (tools/setup.sh installs them)"
        if os.environ.get("CI") == "true":
            pytest.fail(reason)
        pytest.skip(reason)
    sound = tmp_path / "chirp.wav"
    write_chirp(sound)
    env, out = openal_wave_env(tmp_path)
    if not device:
        env = {**os.environ, "ALSOFT_DRIVERS": "null_none", "OMP_NUM_THREADS": "1"}
    demo = Path(str(files("snhc.content") / "default" / "demo.bap"))
    done = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 800x600x24", sys.executable, "-m",
                           "snhc.tools.cli", "play", str(demo), "--size", "320x240",
                           "--audio", str(sound), "--quit-after", "1.5"],
                          env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "quit: time limit" in done.stdout
    if not device:
        assert "no audio device: playing chirp.wav silent\n" in done.stdout
        assert "ALSA" not in done.stderr and "AL lib" not in done.stderr  # only our one line
        return
    runs = heard(out)
    assert runs and runs[0][0][1] == pytest.approx(0.0, abs=0.08)  # from the start, in step
    assert sum(len(r) for r in runs) * 0.02 > 0.5  # and on for most of the 1.5 s
