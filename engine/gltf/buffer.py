"""The binary side of a glTF 2.0 file: one buffer of typed arrays, their views and accessors,
written as a .glb (one file) or a .gltf with its .bin beside it.
"""

from __future__ import annotations

import json
import struct
from pathlib import Path
from typing import Any
from urllib.parse import quote

import numpy as np

from snhc.content.errors import OutputError

ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
_COMPONENT = {  # numpy dtype -> glTF componentType
    np.dtype(np.int8): 5120, np.dtype(np.uint8): 5121, np.dtype(np.int16): 5122,
    np.dtype(np.uint16): 5123, np.dtype(np.uint32): 5125, np.dtype(np.float32): 5126,
}
_TYPE = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}
_GLB_MAGIC, _JSON_CHUNK, _BIN_CHUNK = 0x46546C67, 0x4E4F534A, 0x004E4942


class BufferBuilder:
    """Collects arrays into one little-endian buffer, each in its own 4-byte aligned view."""

    def __init__(self) -> None:
        self.views: list[dict[str, Any]] = []
        self.accessors: list[dict[str, Any]] = []
        self._chunks: list[bytes] = []
        self._length = 0

    def add(self, data: np.ndarray, *, target: int | None = None, bounds: bool = False,
            matrix: bool = False) -> int:
        """Add (count, width) or (count,) data as one accessor; returns its index. `bounds` stores
        min/max (glTF requires them for POSITION and animation inputs); `matrix` makes each row of
        16 one column-major MAT4."""
        array = np.ascontiguousarray(data)
        if array.dtype not in _COMPONENT:
            raise TypeError(f"glTF has no component type for {array.dtype}")
        width = 1 if array.ndim == 1 else int(np.prod(array.shape[1:]))
        rows = array.reshape(len(array), width)
        view: dict[str, Any] = {"buffer": 0, "byteOffset": self._length,
                                "byteLength": rows.nbytes}
        if target is not None:
            view["target"] = target
        self._append(rows.astype(rows.dtype.newbyteorder("<"), copy=False).tobytes())
        self.views.append(view)
        accessor: dict[str, Any] = {
            "bufferView": len(self.views) - 1, "componentType": _COMPONENT[array.dtype],
            "count": len(rows), "type": "MAT4" if matrix else _TYPE[width],
        }
        if bounds:
            accessor["min"] = [_number(v) for v in rows.min(axis=0)]
            accessor["max"] = [_number(v) for v in rows.max(axis=0)]
        self.accessors.append(accessor)
        return len(self.accessors) - 1

    def add_bytes(self, blob: bytes) -> int:
        """Add raw bytes (an image) as a bufferView of their own; returns its index."""
        self.views.append({"buffer": 0, "byteOffset": self._length, "byteLength": len(blob)})
        self._append(blob)
        return len(self.views) - 1

    def _append(self, blob: bytes) -> None:
        pad = -len(blob) % 4
        self._chunks.append(blob + b"\0" * pad)
        self._length += len(blob) + pad

    def data(self) -> bytes:
        return b"".join(self._chunks)


def _number(value: np.generic) -> int | float:
    """A JSON number equal to the stored value (float32 widened exactly to a Python float)."""
    return int(value) if np.issubdtype(value.dtype, np.integer) else float(value)


def write_gltf(document: dict[str, Any], buffer: BufferBuilder, out: Path) -> list[Path]:
    """Write `document` (without buffers/views/accessors) and the buffer: .glb (or .vrma, a
    VRM Animation, the same container) as one file, .gltf as JSON plus OUT.bin. Returns the
    paths written."""
    blob = buffer.data()
    doc = dict(document, bufferViews=buffer.views, accessors=buffer.accessors)
    suffix = out.suffix.lower()
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        if suffix in (".glb", ".vrma"):
            doc["buffers"] = [{"byteLength": len(blob)}]
            out.write_bytes(_glb(doc, blob))
            return [out]
        if suffix == ".gltf":
            side = out.with_suffix(".bin")
            doc["buffers"] = [{"byteLength": len(blob), "uri": quote(side.name)}]  # a URI
            side.write_bytes(blob)
            out.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
            return [out, side]
    except OSError as exc:
        raise OutputError(f"{out}: cannot write: {exc.strerror or exc}") from None
    raise OutputError(f"{out}: a glTF file ends with .glb or .gltf")


def _glb(doc: dict[str, Any], blob: bytes) -> bytes:
    """The binary container: a 12-byte header, a JSON chunk (space-padded), a BIN chunk."""
    text = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    text += b" " * (-len(text) % 4)
    chunks = struct.pack("<II", len(text), _JSON_CHUNK) + text
    chunks += struct.pack("<II", len(blob), _BIN_CHUNK) + blob
    return struct.pack("<III", _GLB_MAGIC, 2, 12 + len(chunks)) + chunks
