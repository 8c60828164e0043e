"""Animation sources as plugins of the entry-point group `snhc.sources`.

The engine finds sources by name (`bap`, `tracker`, ...) and imports a plugin's module only
when that source is opened, so the player never imports the tracker (or torch) unless asked.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib.metadata import EntryPoint, entry_points
from pathlib import Path
from typing import TYPE_CHECKING, cast

from snhc.content.errors import SourceError
from snhc.engine.sources.base import AnimationSource, Sampler, ValueSampler
from snhc.engine.sources.live import LiveFrame, LiveSampler, LiveSource

if TYPE_CHECKING:
    from snhc.content.model import Body

GROUP = "snhc.sources"

__all__ = [
    "GROUP", "AnimationSource", "Sampler", "ValueSampler", "LiveFrame", "LiveSampler",
    "LiveSource", "available_sources", "source_class", "open_source",
]


def available_sources() -> dict[str, EntryPoint]:
    """Registered source plugins by name (nothing is imported)."""
    return {ep.name: ep for ep in entry_points(group=GROUP)}


def source_class(name: str) -> type[AnimationSource]:
    """The class registered under `name`, imported now; it must derive from AnimationSource."""
    found = available_sources()
    if name not in found:
        known = ", ".join(sorted(found)) or "none"
        raise SourceError(f"no animation source named {name!r} (registered: {known})")
    cls = found[name].load()
    if not (isinstance(cls, type) and issubclass(cls, AnimationSource)):
        raise SourceError(f"animation source plugin {name!r} ({found[name].value}) is not an "
                        "AnimationSource subclass")
    return cls


def open_source(spec: str | Path, *, body: Body | str | Path | None = None,
                unit: str = "standard", layout: str = "standard", lenient: bool = False,
                fps: float | None = None) -> AnimationSource:
    """The one source opener: `NAME:ARG` / `NAME:` is plugin NAME given ARG (`tracker:0`);
    anything else (`bap:FILE` too) is a motion file opened by `engine.motion.open_motion` with
    the reading options and `body` (what a .bvh is retargeted onto), as a `BapFileSource`."""
    from snhc.engine.motion import open_motion
    from snhc.engine.sources.bapfile import BapFileSource

    text = str(spec)
    name, sep, arg = text.partition(":")
    plugins = available_sources()
    if sep and name in plugins and name != "bap":
        make = cast(Callable[..., AnimationSource], source_class(name))  # NAME:ARG -> cls(ARG)
        return make(arg) if arg else make()
    path = Path(arg if sep and name == "bap" else text)
    if not path.exists():  # a FIFO or a device is open_motion's to refuse, by what it is
        hint = ""
        if sep and name != "bap" and len(name) > 1:  # a plugin name, not a drive letter
            hint = (f" (nor a source plugin {name!r}; registered: "
                    f"{', '.join(sorted(plugins)) or 'none'})")
        raise SourceError(f"{path}: no such animation file{hint}")
    clip = open_motion(path, body=body, unit=unit, layout=layout, lenient=lenient, fps=fps)
    return BapFileSource(path, clip=clip)
