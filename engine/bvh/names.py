"""BVH joint names -> H-Anim joints: the naming families live in `snhc.content.rigs`, shared
with the glTF/VRM avatar loader (one set of tables; the content layer cannot import this one).
"""

from __future__ import annotations

from snhc.content.rigs import FAMILIES, NECK, SPINE, NameMap, map_names, normalise

__all__ = ["FAMILIES", "NECK", "SPINE", "NameMap", "map_names", "normalise"]
