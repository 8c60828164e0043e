"""MPEG-4 Body Animation Parameters: the 296-BAP table, legacy layouts, `.bap` files."""

from content.bap.layouts import LAYOUTS, Layout
from content.bap.table import BAPS, NUM_BAPS, NUM_STANDARD, UNIT_SI, BapDef, by_name

__all__ = ["BAPS", "LAYOUTS", "NUM_BAPS", "NUM_STANDARD", "UNIT_SI", "BapDef", "Layout", "by_name"]
