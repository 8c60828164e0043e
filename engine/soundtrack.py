"""A soundtrack played in step with the playback clock (`snhc play --audio speech.wav`).

pyglet plays the sound (OpenAL or PulseAudio, whichever the machine has); the clock stays the
master. Once per displayed frame `follow(clock)` makes the sound agree with it: paused when
the clock is paused or past the sound's end, played at the clock's speed (the pitch moves with
it, as on a tape), and sought to the clock's time at every start (pyglet would resume from
its read-ahead, up to a second late) and whenever the two differ by more than `TOLERANCE` (a
step, a restart, a loop wrap). Nothing here ever moves the clock.

Where pyglet finds no audio output it offers a silent driver; `open_soundtrack` then returns
None (the caller says so: `snhc play` prints one line), and the animation plays silent.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

from snhc.content.errors import SourceError
from snhc.engine.clock import Clock

TOLERANCE = 0.06  # seconds the sound may stray from the clock before it is sought back


class AudioPlayer(Protocol):
    """What `Soundtrack` uses of a `pyglet.media.Player`."""

    time: float
    pitch: float
    playing: bool

    def play(self) -> None: ...
    def pause(self) -> None: ...
    def seek(self, timestamp: float) -> None: ...
    def delete(self) -> None: ...


class Soundtrack:
    """A sound of `duration` seconds on an audio player, kept in step with a clock.

    `pyglet.media.Player.time` is a wall timer that ignores the pitch, so the sound's position is
    tracked here: from where it was last put, at the rate it plays (`now` is the clock's wall
    clock; tests inject a fake one)."""

    def __init__(self, player: AudioPlayer, duration: float, name: str = "sound",
                 now: Callable[[], float] = time.perf_counter) -> None:
        self.player = player
        self.duration = duration
        self.name = name
        self.seeks = 0  # how often the clock jumped (a step, a wrap): seeks besides each start
        self._now = now
        self._at, self._wall, self._rate = 0.0, now(), 0.0  # position = at + (now - wall) * rate

    @property
    def position(self) -> float:
        """Where in the sound the player is now, seconds."""
        return min(self._at + (self._now() - self._wall) * self._rate, self.duration)

    def follow(self, clock: Clock) -> None:
        """Make the sound agree with the clock: position, speed and state."""
        t, at = clock.time, self.position
        audible = not clock.paused and t < self.duration
        starting = audible and not self.player.playing
        jumped = abs(at - t) > TOLERANCE and t < self.duration
        if starting or jumped:  # pyglet resumes from its read-ahead, not where it paused
            self.player.seek(t)
            self.seeks += jumped
            at = t
        if self.player.pitch != clock.speed:
            self.player.pitch = clock.speed
        if starting:
            self.player.play()
        elif not audible and self.player.playing:
            self.player.pause()
        self._at, self._wall = at, self._now()
        self._rate = clock.speed if audible else 0.0

    def close(self) -> None:
        self.player.pause()
        self.player.delete()


def audio_driver_name() -> str | None:
    """The audio output pyglet would use ("OpenALDriver", ...), None if only its silent one."""
    media = _pyglet_media()
    driver = media.get_audio_driver()
    if driver is None or type(driver).__name__ == "SilentDriver":
        return None
    return type(driver).__name__


def open_soundtrack(path: str | Path,
                    now: Callable[[], float] = time.perf_counter) -> Soundtrack | None:
    """The sound file at `path` ready to follow a clock; None where there is no audio output
    (the caller says so). A missing or undecodable file is a SourceError."""
    path = Path(path)
    if not path.is_file():
        raise SourceError(f"{path}: no such sound file")
    media = _pyglet_media()
    try:
        sound = media.load(str(path), streaming=False)
    except Exception as exc:  # pyglet raises its own decode errors (and OSError) per codec
        raise SourceError(f"{path}: cannot decode the sound ({exc})") from exc
    if audio_driver_name() is None:
        return None
    player = media.Player()
    player.queue(sound)
    return Soundtrack(player, float(sound.duration or 0.0), path.name, now)


def _pyglet_media() -> Any:
    """pyglet.media, imported on first use with no display connection and no GL context: the
    player's window is glfw's, and pyglet must not open a second one (docs/platform.md)."""
    _quiet_audio_libraries()
    import pyglet

    pyglet.options["headless"] = True
    pyglet.options["shadow_window"] = False
    import pyglet.media

    return pyglet.media


_ALSA_ERROR = ctypes.CFUNCTYPE(None, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                               ctypes.c_int, ctypes.c_char_p)
_alsa_handler = None


def _quiet_audio_libraries() -> None:
    """Where there is no sound card, OpenAL and ALSA print a dozen lines while pyglet probes
    them; the user gets our one line instead."""
    global _alsa_handler
    os.environ.setdefault("ALSOFT_LOGLEVEL", "0")
    name = ctypes.util.find_library("asound")
    if name is None or _alsa_handler is not None:
        return
    _alsa_handler = _ALSA_ERROR(lambda *_: None)  # kept: ALSA calls it for the process's life
    ctypes.CDLL(name).snd_lib_error_set_handler(_alsa_handler)
