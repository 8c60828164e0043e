"""MPEG-4 Body Animation Parameters: the 296-BAP table, legacy layouts, `.bap` files."""

from snhc.content.bap.clip import BapClip, BapFrame, BapHeader
from snhc.content.bap.layouts import LAYOUTS, Layout
from snhc.content.bap.reader import BapFrameReader, iter_bap_frames, read_bap
from snhc.content.bap.table import BAPS, NUM_BAPS, NUM_STANDARD, UNIT_SI, BapDef, by_name
from snhc.content.bap.writer import BapWriter, sequence_name, write_bap

__all__ = [
    "BAPS", "LAYOUTS", "NUM_BAPS", "NUM_STANDARD", "UNIT_SI", "BapClip", "BapDef", "BapFrame",
    "BapFrameReader", "BapHeader", "BapWriter", "Layout", "by_name", "iter_bap_frames",
    "read_bap", "sequence_name", "write_bap",
]
