"""File → Body, with the report `snhc convert` prints: `convert(path) -> Conversion`.

The body gets a provenance record: the source file name and whatever authorship, copyright
and licence text the file states (Humanoid `info`, WorldInfo, X3D `<meta>`, header comments).
"""

from __future__ import annotations

import gzip
import re
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from snhc.content.centres import centre_warnings, misplaced
from snhc.content.centres import fit_centres as fit
from snhc.content.checks import clamp_materials, escape_text, far_points
from snhc.content.errors import SnhcError
from snhc.content.hanim import Extraction, extract, find_humanoids
from snhc.content.load import AVATAR_SUFFIXES, X3D_SUFFIXES
from snhc.content.vrml import parse_file
from snhc.content.vrml.scene import Scene

_RIGHTS = re.compile(r"copyright|\(c\)|©|rights reserved|licen[cs]e|usage|commercial", re.I)
_HEADER_BYTES = 16 << 10


@dataclass
class Conversion(Extraction):
    """The extraction report, with parse timings and the file it came from."""

    source: Path | None = None


def convert(path: str | Path, progress: Callable[[str], None] | None = None, *,
            fit_centres: bool = False) -> Conversion:
    """Read a VRML 2.0 (.wrl, gzipped or not) or X3D (.x3d, gzipped or not) H-Anim model
    into a Body. `fit_centres` moves misplaced joint centres next to their geometry."""
    path = Path(path)
    if path.is_dir():
        raise SnhcError(f"{path}: is a folder; give a model file (.wrl, .wrl.gz or .x3d)")
    if path.name.lower().endswith(AVATAR_SUFFIXES):
        raise SnhcError(f"{path}: is a glTF/VRM avatar: use it as it is, with --body (snhc info "
                        "shows what is read); content packs hold VRML/X3D bodies")
    if not path.is_file():
        what = "not a regular file" if path.exists() else "no such file"
        raise SnhcError(f"{path}: {what}")
    say = progress or (lambda message: None)
    start = time.perf_counter()
    say(f"parsing {path.name} ({path.stat().st_size / 1024:.0f} KiB)")
    scene = parse_file(path)
    parsed = time.perf_counter()
    say("extracting the humanoid")
    result = extract(scene)
    body = result.body
    body.provenance = provenance(path, scene)
    found = far_points(scene) + clamp_materials(body.materials) + escape_text(body)
    wrong = misplaced(body)
    if fit_centres:
        fit(body, [i for i, _ in wrong])
    found += centre_warnings(wrong, body, fit_centres)
    stats = dict(result.stats)
    lo, hi = body.bounds()
    stats.update(
        height=round(float(hi[1] - lo[1]), 6),
        fit_scale=round(body.fit_scale(), 6),
        parse_s=round(parsed - start, 4),
        extract_s=round(time.perf_counter() - parsed, 4),
    )
    # our findings first: the parser may add one line per missing Inline or EXTERNPROTO
    diagnostics = result.diagnostics + found + list(scene.diagnostics)
    return Conversion(body, result.mapped, diagnostics, stats, result.sites, result.missing,
                      source=path)


# --- provenance --------------------------------------------------------------------------------


def _header_comments(path: Path) -> list[str]:
    """Comment lines at the top of a VRML file that state rights (the parser drops comments)."""
    with path.open("rb") as fh:
        raw = fh.read(_HEADER_BYTES)
    if raw[:2] == b"\x1f\x8b":
        with gzip.open(path, "rb") as fh:
            raw = fh.read(_HEADER_BYTES)
    text = raw.decode("utf-8", errors="replace")
    out = []
    for line in text.splitlines()[1:]:
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            break  # only the leading comment block
        body = stripped.lstrip("#").strip(" -")
        if body and _RIGHTS.search(body):
            out.append(body)
    return out


def _strings(value: object) -> list[str]:
    """An MFString field's value as a list of str (an unknown node's field may be anything)."""
    return [str(v) for v in value] if isinstance(value, list) else []


def _info_items(info: list[str]) -> dict[str, str]:
    items = {}
    for entry in info:
        key, sep, value = str(entry).partition("=")
        if sep and key.strip() and value.strip():
            items[key.strip()] = " ".join(value.split())
    return items


def _world_info(scene: Scene) -> tuple[str, list[str]]:
    title, rights = "", []
    for node in scene.walk():
        if node.type != "WorldInfo":
            continue
        title = title or str(node.fields.get("title") or "").strip()
        for entry in _strings(node.fields.get("info")):
            lines = [ln.strip() for ln in str(entry).splitlines()]
            for k, line in enumerate(lines):
                if not _RIGHTS.search(line):
                    continue
                if line.endswith(":") and k + 1 < len(lines):  # "Copyright:" heads the terms
                    line = f"{line} {lines[k + 1]}".strip()
                rights.append(line)
    return " ".join(title.split()), rights


def _distinct(texts: list[str]) -> list[str]:
    """Non-empty texts, dropping any that another one already contains (case-insensitive)."""
    items = list(dict.fromkeys(t for t in texts if t))
    return [
        t
        for t in items
        if not any(t.lower() in o.lower() and t.lower() != o.lower() for o in items)
    ]


def provenance(path: Path, scene: Scene) -> dict[str, str]:
    """Source file name plus the authorship and rights text the file itself states."""
    out = {"source": path.name}
    humanoids = find_humanoids(scene)
    items = _info_items(_strings(humanoids[0].fields.get("info"))) if humanoids else {}
    meta = scene.meta or {}
    title, world_rights = _world_info(scene)
    out["title"] = meta.get("title") or title
    out["author"] = items.get("authorName") or meta.get("creator", "")
    rights = [items.get("copyright", ""), meta.get("rights", "")]
    rights += world_rights
    if not path.name.lower().endswith(X3D_SUFFIXES):  # XML comments are not rights statements
        rights += _header_comments(path)
    out["copyright"] = " | ".join(_distinct(rights))
    out["usage"] = items.get("usageRestrictions", "")
    out["license"] = meta.get("license", "")
    out["humanoid_version"] = items.get("humanoidVersion", "")
    return {k: v for k, v in out.items() if v}
