"""The engine: a scene of characters, the systems that animate and draw it, and the play loop.

`Engine` owns an ECS `World`. `add_character` binds an animation source to a body's joint graph;
`update(t)` runs animation → skeleton (→ render) at scene time t; `render_frame(k)` is the
deterministic mode (frame k at exactly k / fps, for tests and export); `Player` is the
real-time loop that a window drives (keys → clock controls, an on-screen status line).
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from snhc.content.errors import SnhcError
from snhc.content.load import load_body  # noqa: F401  (re-exported for the commands)
from snhc.engine.clock import Clock
from snhc.engine.ecs import Entity, World
from snhc.engine.scene import Animation, CameraView, Character, Light, Placement, Skeleton
from snhc.engine.sources.base import AnimationSource
from snhc.engine.systems import AnimationSystem, RenderSystem, SkeletonSystem

if TYPE_CHECKING:
    from snhc.content.model import Body
    from snhc.engine.render.camera import Camera
    from snhc.engine.render.renderer import Renderer

VIEW_SAMPLES = 240  # frames of a clip at which `Engine.view_points` poses the characters
MIN_VIEW_SAMPLES = 12


def joint_box_corners(body: Body) -> tuple[np.ndarray, np.ndarray]:
    """(K, 4) homogeneous corners of the rest-pose box around each joint's vertices (8 per
    joint that has any; a skin vertex counts for its heaviest joint) and (K,) their joints."""
    joints, points = [], []
    for seg in body.segments:
        if len(seg.positions) == 0:
            continue
        if seg.skin_joints is None:
            owner = np.full(len(seg.positions), seg.joint)
        else:
            heaviest = np.argmax(seg.skin_weights, axis=1)
            owner = np.asarray(seg.skin_joints)[np.arange(len(heaviest)), heaviest]
        joints.append(owner)
        points.append(np.asarray(seg.positions, dtype=np.float64))
    if not points:  # no geometry: the joint centres themselves
        centers = np.asarray([j.center for j in body.joints], dtype=np.float64)
        return np.c_[centers, np.ones(len(centers))], np.arange(len(centers))
    owner, pts = np.concatenate(joints), np.concatenate(points)
    corners, which = [], []
    for j in np.unique(owner):
        mine = pts[owner == j]
        lo, hi = mine.min(axis=0), mine.max(axis=0)
        corners += [(x, y, z, 1.0) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                    for z in (lo[2], hi[2])]
        which += [int(j)] * 8
    return np.array(corners), np.array(which)


class Engine:
    """A scene and its systems. Without a renderer it animates only (benchmarks, tests)."""

    def __init__(self, renderer: Renderer | None = None) -> None:
        self.world = World()
        self.renderer = renderer
        self.world.systems = [AnimationSystem(), SkeletonSystem()]
        if renderer is not None:
            from snhc.engine.render import renderer as rig

            self.world.systems.append(RenderSystem(renderer))
            for direction, color in rig.DEFAULT_LIGHTS:  # key, then fill
                self.add_light(direction, color)
        self._graphs: dict[int, object] = {}  # id(body) -> JointGraph, shared by equal bodies
        self._samplers: dict[tuple[int, int], object] = {}
        self._corners: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # id(body) -> joint boxes

    # -- building the scene --------------------------------------------------------------
    def add_character(
        self,
        body: Body,
        source: AnimationSource,
        *,
        start: float = 0.0,
        loop: bool = False,
        placement: Placement | None = None,
        name: str | None = None,
    ) -> Entity:
        """A character playing `source` from scene time `start` on."""
        graph = self.graph_for(body)
        key = (id(source), id(graph))
        if key not in self._samplers:  # one binding per (clip, body): sampled as a batch
            self._samplers[key] = source.bind(graph)
        return self.world.create(
            Character(name or body.name, body),
            Skeleton(graph),
            Animation(source, self._samplers[key], start, loop),
            placement or Placement(),
        )

    def add_lineup(self, body: Body, entries: list[tuple[AnimationSource, float]]) -> list[Entity]:
        """Characters side by side along x (centred on 0), one per (source, start time), spaced
        so that over the whole scene no two reach into each other (arms held out included)."""
        entities = [self.add_character(body, source, start=start) for source, start in entries]
        if len(entities) < 2:
            return entities
        times = self._view_times()
        extents = []
        for entity in entities:
            x = self._posed_points(entity, times)[:, 0]
            extents.append((float(x.min()), float(x.max())))
        lo, hi = body.bounds()
        gap = 0.15 * float(hi[1] - lo[1])
        # neighbours i, i+1 clear each other when x_{i+1} - x_i >= right reach of i - left of i+1
        reach = max(extents[i][1] - extents[i + 1][0] for i in range(len(extents) - 1))
        spacing = max(reach + gap, 1.5 * float(hi[0] - lo[0]))
        middle = (len(entities) - 1) / 2
        for i, entity in enumerate(entities):
            self.world.add(entity, Placement.at(x=(i - middle) * spacing))
        return entities

    def graph_for(self, body: Body):
        from snhc.engine.pose import JointGraph

        key = id(body)
        if key not in self._graphs:
            self._graphs[key] = JointGraph.from_body(body)
        return self._graphs[key]

    def set_camera(self, camera: Camera) -> Entity:
        for entity, _ in list(self.world.query(CameraView)):
            self.world.destroy(entity)
        return self.world.create(CameraView(camera))

    def add_light(self, direction: tuple[float, float, float],
                  color: tuple[float, float, float] = (1.0, 1.0, 1.0)) -> Entity:
        """A directional light (the direction it travels); the first light is the key, which
        casts the shadow. `world.destroy(entity)` takes a light away."""
        return self.world.create(Light(tuple(float(v) for v in direction),
                                       tuple(float(v) for v in color)))

    def lights(self) -> list[tuple[Entity, Light]]:
        return list(self.world.query(Light))

    def frame_camera(self, preset: str = "front", aspect: float = 4 / 3) -> Camera:
        """A preset camera that keeps every character in view over the whole animation
        (`view_points`), made the scene's camera."""
        from snhc.engine.render.camera import Camera

        bounds = self.bounds()
        points = self.view_points()
        camera = Camera.preset(preset, _box(points), aspect=aspect, points=points)
        self.set_camera(camera)
        if self.renderer is not None:  # the floor goes under every character, not the first
            from snhc.engine.render.renderer import Floor

            self.renderer.floor = Floor.under(bounds)
        return camera

    # -- reading the scene ---------------------------------------------------------------
    def characters(self) -> Iterator[tuple[Entity, Character, Animation]]:
        yield from self.world.query(Character, Animation)

    @property
    def fps(self) -> float:
        """The scene plays at its first character's frame rate (the .bap file's)."""
        for _, _, anim in self.characters():
            return float(anim.source.fps)
        raise SnhcError("the scene has no characters")

    @property
    def duration(self) -> float | None:
        """Seconds until the last character's clip ends; None if any source is live."""
        ends = []
        for _, _, anim in self.characters():
            if anim.source.duration is None:
                return None
            ends.append(anim.start + anim.source.duration)
        return max(ends) if ends else None

    @property
    def frames(self) -> int | None:
        d = self.duration
        return None if d is None else max(1, math.ceil(d * self.fps - 1e-6))

    def bounds(self) -> np.ndarray:
        """(2, 3) box around every character's rest pose, in the scene frame."""
        boxes = []
        for _, char, place in self.world.query(Character, Placement):
            lo, hi = char.body.bounds()
            corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                                for z in (lo[2], hi[2])])
            moved = corners @ place.as_matrix().T
            boxes.append(moved[:, :3])
        if not boxes:
            raise SnhcError("the scene has no characters")
        pts = np.concatenate(boxes)
        return np.stack([pts.min(axis=0), pts.max(axis=0)])

    def view_points(self, samples: int = VIEW_SAMPLES) -> np.ndarray:
        """(K, 3) scene points a camera should keep in view to show the whole animation.

        For clips: every character's geometry at up to `samples` evenly spaced frames of the
        scene (every frame of a shorter one; N characters share them, but get at least
        `MIN_VIEW_SAMPLES` each), each joint's vertices standing in as the 8 corners of their
        box. A live source has no future to look at: the corners of its rest
        box grown by a share of the figure's height (more above, where raised hands go).
        """
        if self.duration is None:
            bounds = self.bounds()
            height = float(bounds[1, 1] - bounds[0, 1])
            lo, hi = bounds + np.array([[-0.1, -0.02, -0.1], [0.1, 0.18, 0.1]]) * height
            return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                             for z in (lo[2], hi[2])])
        entities = [entity for entity, _ in self.world.query(Character)]
        # a crowd shares the budget (its box is set by its outer members, with the margin)
        times = self._view_times(max(samples // len(entities), MIN_VIEW_SAMPLES))
        return np.concatenate([self._posed_points(entity, times) for entity in entities])

    def _view_times(self, samples: int = VIEW_SAMPLES) -> np.ndarray:
        """Up to `samples` evenly spaced frame times over the scene (all its frames if fewer)."""
        frames = self.frames or 1
        return np.linspace(0.0, (frames - 1) / self.fps, min(frames, samples))

    def _posed_points(self, entity: Entity, times: np.ndarray) -> np.ndarray:
        """(K, 3) scene-frame corners of one character's joint boxes, posed at each of `times`."""
        from snhc.engine.pose import forward_kinematics, skinning_matrices

        char, skel = self.world.get(entity, Character), self.world.get(entity, Skeleton)
        anim, place = self.world.get(entity, Animation), self.world.get(entity, Placement)
        key = id(char.body)
        if key not in self._corners:
            self._corners[key] = joint_box_corners(char.body)
        corners, joints = self._corners[key]
        pose = anim.sampler.sample(np.maximum(times - anim.start, 0.0), loop=anim.loop)
        palettes = skinning_matrices(skel.graph, forward_kinematics(skel.graph, pose))
        posed = np.einsum("skij,kj->ski", palettes[:, joints], corners).reshape(-1, 4)
        return (posed @ place.as_matrix().T)[:, :3]

    def report(self) -> list[str]:
        """What each body does with the BAPs it lacks joints for (the pose layer's fold rule)."""
        lines = []
        seen = set()
        for _, _, anim in self.characters():
            if id(anim.sampler) in seen:
                continue
            seen.add(id(anim.sampler))
            # a clip binding reports only the BAPs its clip uses; a live one, the whole table
            reporter = anim.sampler if hasattr(anim.sampler, "report") else anim.sampler.graph
            lines.append(f"{anim.source.name}: {reporter.report()}")
        return lines

    def make_clock(self, **kw) -> Clock:
        """The scene's playback clock (at the scene's rate and length), kept in the world as the
        component of a scene entity so that any system can read where playback is."""
        for entity, _ in list(self.world.query(Clock)):
            self.world.destroy(entity)
        clock = Clock(self.fps, self.frames, **kw)
        self.world.create(clock)
        return clock

    @property
    def clock(self) -> Clock | None:
        return self.world.single(Clock)

    @property
    def camera(self) -> Camera | None:
        view = self.world.single(CameraView)
        return None if view is None else view.camera

    # -- running -------------------------------------------------------------------------
    def update(self, t: float) -> None:
        """Animate (and draw, with a renderer) the scene at scene time t."""
        self.world.update(t)

    def render_frame(self, k: int) -> np.ndarray:
        """Deterministic mode: frame k at exactly k / fps, as (H, W, 3) uint8."""
        if self.renderer is None:
            raise RuntimeError("render_frame needs an engine with a renderer")
        self.update(k / self.fps)
        return self.renderer.read_rgb()

    def sources(self) -> list[AnimationSource]:
        """Each distinct source once, in the order characters were added."""
        found: dict[int, AnimationSource] = {}
        for _, _, anim in self.characters():
            found.setdefault(id(anim.source), anim.source)
        return list(found.values())

    def start(self) -> None:
        """Start every source (a live source starts its producer here)."""
        for source in self.sources():
            getattr(source, "start", lambda: None)()

    def close(self) -> None:
        for source in self.sources():
            getattr(source, "close", lambda: None)()


def status_line(name: str, clock: Clock, display_fps: float) -> str:
    """The on-screen line: file, frame, time, speed, fps and the clock's state."""
    frames = f"/{clock.frames}" if clock.frames is not None else ""
    state = " paused" if clock.paused else ""
    state += " loop" if clock.loop else ""
    state += f" dropped {clock.dropped}" if clock.dropped else ""
    return (f"{name}  frame {clock.frame}{frames}  {clock.time:.2f}s  "
            f"{clock.speed:g}x  {display_fps:.0f} fps{state}")


# key name -> what it does to the clock (the window reports keys by these names)
KEYS: dict[str, Callable[[Clock], None]] = {
    "space": Clock.toggle_pause,
    "right": lambda c: c.step(1),
    "left": lambda c: c.step(-1),
    "]": Clock.faster,
    "[": Clock.slower,
    "home": Clock.restart,
    "l": lambda c: c.set_loop(not c.loop),
}


class Player:
    """The real-time loop: one clock tick, one scene update and one status line per display frame.

    The window calls `on_key(name)` for each key press and `frame()` once per displayed frame;
    `running` turns False on Esc.
    """

    def __init__(self, engine: Engine, clock: Clock, name: str,
                 now: Callable[[], float] = time.perf_counter) -> None:
        self.engine = engine
        self.clock = clock
        self.name = name
        self.running = True
        self.quit_reason = ""
        self._now = now
        self._fps = 0.0
        self._last = None

    def on_key(self, key: str) -> None:
        if key == "escape":
            self.running = False
            self.quit_reason = "escape"
        elif key == "n":  # neutral: a live source (the tracker) takes the next frames as rest
            for source in self.engine.sources():
                getattr(source, "recalibrate", lambda: None)()
        elif key in KEYS:
            KEYS[key](self.clock)

    def frame(self) -> str:
        """Advance and draw one display frame; returns the status line to draw over it."""
        tick = self.clock.tick()
        self.engine.update(tick.time)
        wall = self._now()
        if self._last is not None and wall > self._last:
            inst = 1.0 / (wall - self._last)
            self._fps = inst if self._fps == 0 else 0.9 * self._fps + 0.1 * inst
        self._last = wall
        return status_line(self.name, self.clock, self._fps)


# -- the window ------------------------------------------------------------------------------
NO_DISPLAY = ("no display to open a window on ($DISPLAY is not set); render to a file instead: "
              "snhc render FILE.bap --out out/clip.mp4")


def has_display() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def glfw_key_names() -> dict[int, str]:
    import glfw

    return {glfw.KEY_SPACE: "space", glfw.KEY_RIGHT: "right", glfw.KEY_LEFT: "left",
            glfw.KEY_LEFT_BRACKET: "[", glfw.KEY_RIGHT_BRACKET: "]", glfw.KEY_HOME: "home",
            glfw.KEY_L: "l", glfw.KEY_N: "n", glfw.KEY_ESCAPE: "escape"}


def play_window(
    source: AnimationSource,
    body: Body,
    *,
    size: tuple[int, int] = (960, 720),
    camera: str = "front",
    speed: float = 1.0,
    loop: bool = False,
    screenshot: Path | None = None,
    screenshot_frame: int = 10,
    quit_after: float | None = None,
    report: bool = True,
    also: list[tuple[AnimationSource, float]] = (),
) -> Player:
    """Play `source` on `body` in a glfw window until Esc or close; returns the player.

    The player's `quit_reason` says why it stopped ("escape", "window closed", "time limit") and
    its clock where.

    Only the window's GLX context is created here (never EGL in the same process; see
    platform-notes.md). `screenshot` saves the drawn frame number `screenshot_frame` (status
    line included) as a PNG; `quit_after` stops after that many wall seconds. Both are test hooks.
    `report` prints what the body does with the BAPs (driven, folded, dropped) first. `also`
    adds more characters beside the first, each a (source, start time in seconds).
    """
    import glfw

    from snhc.engine.render.window import Window

    if not has_display():
        raise SnhcError(NO_DISPLAY)
    try:
        win = Window(size, f"snhc play - {source.name}")
    except SnhcError as exc:
        raise SnhcError(f"{exc}; to render to a file instead: snhc render FILE.bap --out "
                        "out/clip.mp4") from exc
    engine = Engine(win.renderer)
    try:
        engine.add_lineup(body, [(source, 0.0), *also])
        if report:
            print("\n".join(engine.report()), flush=True)
        points = engine.view_points()
        engine.set_camera(win.frame(_box(points), camera, points=points))
        refresh = _refresh_rate(glfw)
        clock = engine.make_clock(speed=speed, loop=loop, display_fps=refresh)
        player = Player(engine, clock, source.name)
        names = glfw_key_names()

        def on_key(key: int, action: int, mods: int) -> None:
            if action in (glfw.PRESS, glfw.REPEAT) and key in names:
                player.on_key(names[key])

        win.on_key = on_key
        engine.start()
        clock.restart()  # start-up time is not animation time
        _run_loop(win, player, 1.0 / (refresh or 60.0), screenshot, screenshot_frame, quit_after)
        player.quit_reason = player.quit_reason or "window closed"
        return player
    finally:
        engine.close()
        win.close()


def _run_loop(win, player: Player, period: float, screenshot: Path | None,
              screenshot_frame: int, quit_after: float | None) -> None:
    """Poll, tick, draw, swap until Esc or close; never faster than one frame per `period`
    (Xvfb has no vsync to hold the loop back)."""
    started, drawn = time.perf_counter(), 0
    while player.running and not win.should_close:
        began = time.perf_counter()
        win.poll()
        win.renderer.draw_text(player.frame(), (8, 8))
        drawn += 1
        if screenshot is not None and drawn == screenshot_frame:
            _save_png(win.screenshot(), screenshot)
        win.swap()
        spare = period - (time.perf_counter() - began)
        if spare > 0.001:
            time.sleep(spare)
        if quit_after is not None and time.perf_counter() - started > quit_after:
            player.quit_reason = "time limit"
            return


def _box(points: np.ndarray) -> np.ndarray:
    return np.stack([points.min(axis=0), points.max(axis=0)])


def _refresh_rate(glfw) -> float | None:
    monitor = glfw.get_primary_monitor()
    mode = glfw.get_video_mode(monitor) if monitor else None
    return float(mode.refresh_rate) if mode and mode.refresh_rate else None


def _save_png(rgb: np.ndarray, path: Path) -> None:
    from PIL import Image

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".part.png")
    Image.fromarray(rgb).save(tmp)
    tmp.replace(path)  # whoever waits for the file never sees half of it
