"""glfw key codes -> the player's key names (`snhc.engine.player.KEYS`, plus Esc, N and B)."""

from __future__ import annotations

import glfw

NAMES: dict[int, str] = {
    glfw.KEY_SPACE: "space", glfw.KEY_RIGHT: "right", glfw.KEY_LEFT: "left",
    glfw.KEY_LEFT_BRACKET: "[", glfw.KEY_RIGHT_BRACKET: "]", glfw.KEY_HOME: "home",
    glfw.KEY_L: "l", glfw.KEY_N: "n", glfw.KEY_B: "b", glfw.KEY_ESCAPE: "escape",
}


def key_name(key: int, action: int) -> str | None:
    """The name of a pressed (or auto-repeated) key the player knows, else None."""
    if action in (glfw.PRESS, glfw.REPEAT):
        return NAMES.get(key)
    return None
