"""The binary side of a glTF 2.0 file: one buffer of typed arrays, their views and accessors,
written as a .glb (one file) or a .gltf with its .bin beside it.
"""

from __future__ import annotations

import json
import os
import struct
from collections.abc import Sequence
from pathlib import Path
from typing import Any
from urllib.parse import quote

import numpy as np

from snhc.content.errors import OutputError
from snhc.content.outputs import check_file, staged_files

ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
_COMPONENT = {  # numpy dtype -> glTF componentType
    np.dtype(np.int8): 5120, np.dtype(np.uint8): 5121, np.dtype(np.int16): 5122,
    np.dtype(np.uint16): 5123, np.dtype(np.uint32): 5125, np.dtype(np.float32): 5126,
}
_TYPE = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}
MAX_GLTF_JSON = 64 << 20  # an existing .gltf read for its buffer URIs: no bigger than this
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


GLTF_SUFFIXES = (".glb", ".gltf")
CONTAINER_SUFFIXES = (*GLTF_SUFFIXES, ".vrma")  # what write_gltf writes: .vrma is a .glb


def check_gltf_output(out: Path, inputs: Sequence[str | Path] = (),
                      suffixes: tuple[str, ...] = GLTF_SUFFIXES) -> list[Path]:
    """The files a glTF export to `out` writes (.glb, .vrma: itself; .gltf: itself and OUT.bin
    beside it), checked (`snhc.content.outputs`). The sidecar is refused if it exists and is not
    the buffer of the .gltf being replaced: another program's .bin is not overwritten."""
    check_file(out, inputs=inputs, suffixes=suffixes, what="a glTF file")
    if out.suffix.lower() != ".gltf":
        return [out]
    side = sidecar(out)
    check_file(side, inputs=inputs)
    if os.path.lexists(side) and quote(side.name) not in _buffer_uris(out):
        raise OutputError(f"{side}: exists and is not the buffer of {out.name}; not "
                          "overwritten (move it away, or export to .glb)")
    return [out, side]


def sidecar(out: Path) -> Path:
    """The .bin a .gltf names as its buffer: OUT.bin beside it."""
    return out.with_suffix(".bin")


def _buffer_uris(gltf: Path) -> list[str]:
    """The buffer URIs of an existing .gltf (none if it is not there or not glTF JSON)."""
    try:
        if gltf.stat().st_size > MAX_GLTF_JSON:
            return []
        doc = json.loads(gltf.read_text(encoding="utf-8"))
        return [b.get("uri", "") for b in doc.get("buffers", []) if isinstance(b, dict)]
    except (OSError, ValueError, AttributeError, RecursionError):
        return []


def write_gltf(document: dict[str, Any], buffer: BufferBuilder, out: Path) -> list[Path]:
    """Write `document` (without buffers/views/accessors) and the buffer: .glb (or .vrma, a
    VRM Animation, the same container) as one file, .gltf as JSON plus OUT.bin. Both are
    staged (`snhc.content.outputs`) and the .bin is put in place first, so a failure leaves
    neither and the earlier files as they were. Returns the paths written."""
    paths = check_gltf_output(out, suffixes=CONTAINER_SUFFIXES)
    blob = buffer.data()
    doc = dict(document, bufferViews=buffer.views, accessors=buffer.accessors)
    if len(paths) == 1:
        doc["buffers"] = [{"byteLength": len(blob)}]
        with staged_files(out) as (tmp,):
            tmp.write_bytes(_glb(doc, blob))
        return paths
    side = paths[1]
    doc["buffers"] = [{"byteLength": len(blob), "uri": quote(side.name)}]  # a URI
    with staged_files(side, out) as (tmp_side, tmp_out):
        tmp_side.write_bytes(blob)
        tmp_out.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    return paths


def _glb(doc: dict[str, Any], blob: bytes) -> bytes:
    """The binary container: a 12-byte header, a JSON chunk (space-padded), a BIN chunk."""
    text = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    text += b" " * (-len(text) % 4)
    chunks = struct.pack("<II", len(text), _JSON_CHUNK) + text
    chunks += struct.pack("<II", len(blob), _BIN_CHUNK) + blob
    return struct.pack("<III", _GLB_MAGIC, 2, 12 + len(chunks)) + chunks
