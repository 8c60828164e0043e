"""A glTF 2.0 file as its JSON document and its binary data: `.glb`/`.vrm`/`.vrma` (the binary
container) or `.gltf` (JSON, with external or `data:` URI buffers and images).

Read with `json` and numpy rather than pygltflib: on the shared avatars it is 10-150x faster
(Michelle.glb 6 ms against 690 ms, benchmarks/bench_gltf_read.py) and pygltflib takes a `.vrm`
for JSON by its suffix. Accessors become numpy arrays (strided views, normalised integers,
sparse substitution); every index and range is checked, and a file that breaks the format is
one `SnhcError` line naming the file and what is wrong.
"""

from __future__ import annotations

import base64
import json
import struct
from pathlib import Path
from typing import Any
from urllib.parse import unquote

import numpy as np

from snhc.content.errors import SnhcError

GLB_MAGIC = b"glTF"
JSON_CHUNK, BIN_CHUNK = 0x4E4F534A, 0x004E4942
MAX_BYTES = 1 << 30  # a file (or one of its buffers) larger than this is refused

COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16,
              5125: np.uint32, 5126: np.float32}
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
# what a required extension means for snhc: decoded here, or refused with what to do
DECODED = {
    "KHR_mesh_quantization",  # integer attributes: the accessors below decode any type
    "KHR_texture_transform",  # baked into the texture coordinates (materials.py)
    "KHR_materials_unlit", "KHR_materials_emissive_strength", "KHR_materials_specular",
    "KHR_materials_ior", "VRMC_materials_mtoon",  # shading hints: drawn lit, base colour kept
}
REFUSED = {
    "EXT_meshopt_compression": "its buffers are meshopt-compressed, which snhc does not "
                               "decode: write it uncompressed (gltfpack -noq without -c, or "
                               "gltf-transform copy)",
    "KHR_draco_mesh_compression": "its meshes are Draco-compressed, which snhc does not "
                                  "decode: write it uncompressed (gltf-transform copy)",
    "KHR_texture_basisu": "its textures are KTX2/Basis, which snhc does not decode: write "
                          "PNG or JPEG textures (gltf-transform png)",
}


class Document:
    """The JSON of one glTF file and its buffers, with typed access and clear errors."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.source = str(self.path)
        self.json, self._glb_bin = _read(self.path)
        self._buffers: dict[int, bytes] = {}
        self._check_version()

    # -- errors and lists -------------------------------------------------------------------
    def error(self, message: str) -> SnhcError:
        return SnhcError(f"{self.source}: {message}")

    def list(self, key: str) -> list[dict[str, Any]]:
        items = self.json.get(key, [])
        if not isinstance(items, list) or not all(isinstance(i, dict) for i in items):
            raise self.error(f"'{key}' is not a list of objects")
        return items

    def item(self, key: str, index: Any, what: str = "") -> dict[str, Any]:
        """`json[key][index]`, refused when the index is not one of them."""
        items = self.list(key)
        if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(items):
            where = f" ({what})" if what else ""
            raise self.error(f"{key}[{index!r}]{where} does not exist ({len(items)} {key})")
        return items[index]

    @property
    def extensions(self) -> dict[str, Any]:
        ext = self.json.get("extensions", {})
        return ext if isinstance(ext, dict) else {}

    def _check_version(self) -> None:
        asset = self.json.get("asset")
        version = str(asset.get("version", "")) if isinstance(asset, dict) else ""
        if not version.startswith("2."):
            raise self.error(f"not a glTF 2.0 file (asset.version is {version or 'missing'})")

    def check_extensions(self) -> None:
        """Refuse a file that needs an extension snhc cannot read, naming it and what to do."""
        used = self.json.get("extensionsUsed", []) or []
        required = set(self.json.get("extensionsRequired", []) or [])
        for name in [*REFUSED, *sorted(required)]:
            if name in REFUSED and (name in used or name in required):
                raise self.error(f"uses {name}: {REFUSED[name]}")
            if name in required and name not in DECODED and name != "EXT_texture_webp":
                raise self.error(f"requires the extension {name}, which snhc does not read")

    # -- buffers and accessors --------------------------------------------------------------
    def buffer(self, index: int) -> bytes:
        if index not in self._buffers:
            spec = self.item("buffers", index)
            uri = spec.get("uri")
            if uri is None:
                if index != 0 or self._glb_bin is None:
                    raise self.error(f"buffers[{index}] has no uri and there is no GLB data")
                data = self._glb_bin
            else:
                data = self.uri_bytes(str(uri), f"buffers[{index}]")
            if len(data) < int(spec.get("byteLength", 0)):
                raise self.error(f"buffers[{index}] holds {len(data)} bytes, fewer than its "
                                 f"byteLength {spec.get('byteLength')}")
            self._buffers[index] = data
        return self._buffers[index]

    def uri_bytes(self, uri: str, what: str) -> bytes:
        """The bytes of a `data:` URI or of a file beside this one (never outside its folder)."""
        if uri.startswith("data:"):
            head, _, payload = uri.partition(",")
            try:
                return base64.b64decode(payload) if head.endswith(";base64") else \
                    unquote(payload).encode("latin-1")
            except ValueError as exc:
                raise self.error(f"{what}: a data URI that does not decode ({exc})") from None
        folder = self.path.parent.resolve()
        file = (folder / unquote(uri)).resolve()
        if folder not in file.parents:
            raise self.error(f"{what}: refused uri {uri!r}: it leaves the file's folder")
        if not file.is_file():
            raise self.error(f"{what}: the file {uri!r} it names is missing (keep the .gltf's "
                             "files beside it)")
        if file.stat().st_size > MAX_BYTES:
            raise self.error(f"{what}: {uri!r} is over {MAX_BYTES >> 20} MiB")
        return file.read_bytes()

    def view_bytes(self, index: int) -> tuple[bytes, int, int, int | None]:
        """(buffer, offset, length, byteStride) of bufferViews[index], range-checked."""
        view = self.item("bufferViews", index)
        if "extensions" in view and "EXT_meshopt_compression" in view["extensions"]:
            raise self.error(f"uses EXT_meshopt_compression: {REFUSED['EXT_meshopt_compression']}")
        data = self.buffer(_index(view.get("buffer")))
        offset, length = int(view.get("byteOffset", 0)), int(view.get("byteLength", -1))
        if offset < 0 or length < 0 or offset + length > len(data):
            raise self.error(f"bufferViews[{index}] runs outside its buffer")
        stride = view.get("byteStride")
        return data, offset, length, int(stride) if stride is not None else None

    def accessor(self, index: Any, what: str = "") -> np.ndarray:
        """accessors[index] as a (count, width) array (count,) for SCALAR; normalised integer
        types become float32 in 0..1 (or -1..1), as glTF defines them."""
        spec = self.item("accessors", index, what)
        kind, component = spec.get("type"), spec.get("componentType")
        if kind not in WIDTHS or component not in COMPONENTS:
            raise self.error(f"accessors[{index}]: type {kind!r} / componentType {component!r} "
                             "is not one glTF defines")
        width, dtype = WIDTHS[kind], np.dtype(COMPONENTS[component]).newbyteorder("<")
        count = spec.get("count")
        if not isinstance(count, int) or count < 0:
            raise self.error(f"accessors[{index}]: bad count {count!r}")
        if "bufferView" in spec:
            values = self._strided(index, spec, width, dtype, count)
        else:
            values = np.zeros((count, width), dtype)
        if "sparse" in spec:
            values = self._sparse(index, spec["sparse"], values.copy(), dtype)
        if spec.get("normalized") and dtype.kind in "iu":
            top = float(np.iinfo(dtype.type).max)
            values = np.maximum(values.astype(np.float32) / top, -1.0)
        return values.reshape(count) if width == 1 else values

    def _strided(self, index: int, spec: dict[str, Any], width: int, dtype: np.dtype,
                 count: int) -> np.ndarray:
        data, offset, length, stride = self.view_bytes(spec["bufferView"])
        item = width * dtype.itemsize
        stride = stride or item
        start = int(spec.get("byteOffset", 0))
        need = start + (count - 1) * stride + item if count else 0
        if start < 0 or stride < item or need > length:
            raise self.error(f"accessors[{index}] reads past the end of its bufferView")
        raw = np.frombuffer(data, np.uint8, need, offset + start) if count else \
            np.zeros(0, np.uint8)
        rows = np.lib.stride_tricks.as_strided(raw, (count, item), (stride, 1)) if count else \
            np.zeros((0, item), np.uint8)
        return np.ascontiguousarray(rows).view(dtype).reshape(count, width)

    def _sparse(self, index: int, sparse: dict[str, Any], values: np.ndarray,
                dtype: np.dtype) -> np.ndarray:
        n = int(sparse.get("count", 0))
        spots, subs = sparse.get("indices", {}), sparse.get("values", {})
        kind = COMPONENTS.get(spots.get("componentType"))
        if kind is None:
            raise self.error(f"accessors[{index}].sparse: bad index componentType")
        where = self._raw(spots, np.dtype(kind), n, 1).reshape(n)
        if n and int(where.max()) >= len(values):
            raise self.error(f"accessors[{index}].sparse: an index past the accessor's count")
        values[where.astype(np.intp)] = self._raw(subs, dtype, n, values.shape[1])
        return values

    def _raw(self, spec: dict[str, Any], dtype: np.dtype, count: int, width: int) -> np.ndarray:
        data, offset, length, _ = self.view_bytes(_index(spec.get("bufferView")))
        start = offset + int(spec.get("byteOffset", 0))
        if count * width * dtype.itemsize + start - offset > length:
            raise self.error("a sparse accessor reads past the end of its bufferView")
        return np.frombuffer(data, dtype.newbyteorder("<"), count * width, start).reshape(
            count, width)

    # -- images -----------------------------------------------------------------------------
    def image(self, index: Any) -> tuple[bytes, str, str]:
        """(bytes, MIME type, name) of images[index], embedded or by URI."""
        spec = self.item("images", index)
        name = str(spec.get("name", "") or f"image{index}")
        if "bufferView" in spec:
            data, offset, length, _ = self.view_bytes(spec["bufferView"])
            blob = data[offset:offset + length]
        elif "uri" in spec:
            blob = self.uri_bytes(str(spec["uri"]), f"images[{index}]")
        else:
            raise self.error(f"images[{index}] has neither a bufferView nor a uri")
        return blob, str(spec.get("mimeType") or _sniff(blob)), name


def _index(value: Any) -> int:
    """An index from the JSON; anything else becomes -1, which every lookup refuses."""
    return value if isinstance(value, int) and not isinstance(value, bool) else -1


def _sniff(blob: bytes) -> str:
    if blob[:8] == b"\x89PNG\r\n\x1a\n":
        return "image/png"
    if blob[:3] == b"\xff\xd8\xff":
        return "image/jpeg"
    if blob[:4] == b"RIFF" and blob[8:12] == b"WEBP":
        return "image/webp"
    return "application/octet-stream"


def _read(path: Path) -> tuple[dict[str, Any], bytes | None]:
    """The JSON document and the GLB binary chunk (None for a .gltf)."""
    if not path.is_file():
        raise SnhcError(f"{path}: {'not a regular file' if path.exists() else 'no such file'}")
    if path.stat().st_size > MAX_BYTES:
        raise SnhcError(f"{path}: over {MAX_BYTES >> 20} MiB; not read")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise SnhcError(f"{path}: cannot read: {exc.strerror or exc}") from None
    binary = None
    if raw[:4] == GLB_MAGIC:
        text, binary = _glb_chunks(path, raw)
    else:
        text = raw
    try:
        doc = json.loads(text)
    except RecursionError:
        raise SnhcError(f"{path}: not a glTF file (its JSON is nested too deeply)") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        what = "binary glTF" if binary is not None else "glTF (a .glb/.gltf/.vrm file)"
        raise SnhcError(f"{path}: not a {what}: its JSON does not parse ({exc})") from None
    if not isinstance(doc, dict):
        raise SnhcError(f"{path}: not a glTF file (the JSON is not an object)")
    return doc, binary


def _glb_chunks(path: Path, raw: bytes) -> tuple[bytes, bytes | None]:
    """The JSON and BIN chunks of a binary container."""
    if len(raw) < 20:
        raise SnhcError(f"{path}: a binary glTF cut short ({len(raw)} bytes)")
    _, version, total = struct.unpack_from("<4sII", raw, 0)
    if version != 2:
        raise SnhcError(f"{path}: binary glTF version {version}, not 2")
    if total > len(raw):
        raise SnhcError(f"{path}: a binary glTF cut short (header says {total} bytes, the file "
                        f"has {len(raw)})")
    chunks: dict[int, bytes] = {}
    pos = 12
    while pos + 8 <= total:
        length, kind = struct.unpack_from("<II", raw, pos)
        if pos + 8 + length > total:
            raise SnhcError(f"{path}: a binary glTF chunk runs past the end of the file")
        chunks.setdefault(kind, raw[pos + 8:pos + 8 + length])
        pos += 8 + length + (-length % 4)
    if JSON_CHUNK not in chunks:
        raise SnhcError(f"{path}: a binary glTF without its JSON chunk")
    return chunks[JSON_CHUNK], chunks.get(BIN_CHUNK)
