"""Animation sources as plugins of the entry-point group `snhc.sources`.

The engine finds sources by name (`bap`, `tracker`, ...) and imports a plugin's module only
when that source is opened, so the player never imports the tracker (or torch) unless asked.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib.metadata import EntryPoint, entry_points
from pathlib import Path
from typing import cast

from snhc.content.errors import SourceError
from snhc.engine.sources.base import AnimationSource, Sampler
from snhc.engine.sources.live import LiveFrame, LiveSampler, LiveSource

GROUP = "snhc.sources"

__all__ = [
    "GROUP", "AnimationSource", "Sampler", "LiveFrame", "LiveSampler", "LiveSource",
    "available_sources", "source_class", "open_source",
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


def open_source(spec: str | Path) -> AnimationSource:
    """Open `FILE.bap` (the `bap` plugin) or `NAME:ARG` / `NAME:` (plugin NAME, given ARG)."""
    text = str(spec)
    name, sep, arg = text.partition(":")
    plugins = available_sources()
    if sep and name in plugins and name != "bap":
        make = cast(Callable[..., AnimationSource], source_class(name))  # NAME:ARG -> cls(ARG)
        return make(arg) if arg else make()
    path = Path(arg if sep and name == "bap" else text)
    if not path.is_file():
        hint = ""
        if sep and name != "bap" and len(name) > 1:  # a plugin name, not a drive letter
            hint = (f" (nor a source plugin {name!r}; registered: "
                    f"{', '.join(sorted(plugins)) or 'none'})")
        raise SourceError(f"{path}: no such animation file{hint}")
    bap = cast(Callable[[Path], AnimationSource], source_class("bap"))
    return bap(path)
