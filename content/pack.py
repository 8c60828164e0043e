"""The content pack: what the player loads (layout: docs/content-pack.md).

A pack is a folder holding `manifest.json`, the BDP file it names and, from packs made since
levels of detail exist, the body's levels (`body.lod`, content/lod.py), made at pack time so
the player never simplifies a pack's mesh. The manifest says what the pack is (format, version,
name, units, counts, provenance) so a tool can describe a pack without parsing its geometry,
and so a loader can tell a stale or mismatched BDP file. A pack without levels (made before
them) loads as it always did; a version-1 loader ignores the levels file and the key naming it.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from importlib.resources import files
from pathlib import Path

from snhc.content.bdp import dumps, read_bdp
from snhc.content.errors import OutputError, SnhcError
from snhc.content.lod import dumps_lods, fits, make_lods, read_lods
from snhc.content.model import Body
from snhc.content.outputs import check_folder, staged_files

FORMAT = "snhc-pack"
VERSION = 1
MANIFEST = "manifest.json"
BODY_FILE = "body.bdp"
LOD_FILE = "body.lod"  # the levels of detail (optional: packs made before them have none)
MAX_MANIFEST_BYTES = 1 << 20  # a manifest is a page of JSON; anything bigger is not one

# packaged data, found the way an installed package finds its files
DEFAULT_PACK: Path = Path(str(files("snhc.content") / "default" / "avatar"))


def summary(body: Body) -> dict[str, object]:
    """The counts a manifest records for `body`."""
    return {
        "joints": len(body.joints),
        "segments": len(body.segments),
        "materials": len(body.materials),
        "vertices": sum(len(s.positions) for s in body.segments),
        "triangles": sum(len(s.triangles) for s in body.segments),
        "skinned": any(s.skin_joints is not None for s in body.segments),
    }


def is_pack(folder: Path) -> bool:
    """True if `folder` holds a manifest that says it is a content pack."""
    try:
        read_manifest(folder)
    except SnhcError:
        return False
    return True


def check_output(folder: Path, *, force: bool = False, inputs: Sequence[Path] = ()) -> None:
    """Refuse to write a pack over a file, where no folder can be made or written, or (unless
    `force`) into a non-empty folder that is not a content pack."""
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{folder}: a content pack is a folder, and this is a file")
    check_folder(folder, inputs=inputs)  # the project's output checks (snhc.content.outputs)
    if not force and folder.is_dir() and any(folder.iterdir()) and not is_pack(folder):
        raise SnhcError(f"{folder}: a folder with other files, not a content pack: not "
                        "overwritten (choose an empty or new folder, or --force)")


def save_pack(body: Body, path: str | Path, *, force: bool = False) -> Path:
    """Write `body` as a pack folder at `path` (created if needed); returns the folder.

    An existing pack is replaced; a non-empty folder that is not a pack is refused (its
    files may be anything, such as another program's manifest.json) unless `force`. The pack's
    two files are staged (`snhc.content.outputs`): a failure or Ctrl-C leaves the earlier pack as
    it was. The body's levels of detail are written too (`body.lod`: its own `body.lods`, or
    made here).
    """
    folder = Path(path)
    check_output(folder, force=force)
    if any(s.uvs is not None for s in body.segments) or any(m.texture for m in body.materials):
        raise SnhcError(f"{body.name}: a textured avatar does not fit a content pack (BDP 1.0 "
                        "has no texture coordinates or images): use its .glb/.vrm as --body")
    manifest = {
        "format": FORMAT,
        "version": VERSION,
        "name": body.name,
        "body": BODY_FILE,
        "lod": LOD_FILE,
        "metres_per_unit": body.metres_per_unit,
        **summary(body),
        "provenance": dict(body.provenance),
    }
    text = json.dumps(manifest, indent=2, ensure_ascii=False) + "\n"
    lods = body.lods if body.lods and fits(body, body.lods) else make_lods(body)
    new = not folder.exists()
    try:  # all staged, the manifest put in place last: a failure leaves the old pack whole
        with staged_files(folder / BODY_FILE, folder / LOD_FILE, folder / MANIFEST) as (
                bdp, lod, manifest_file):
            bdp.write_text(dumps(body), encoding="utf-8", newline="\n")
            lod.write_text(dumps_lods(body, lods), encoding="utf-8", newline="\n")
            manifest_file.write_text(text, encoding="utf-8")
    except BaseException:
        if new and folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()  # a pack that was never written leaves no empty folder
        raise
    return folder


def read_manifest(path: str | Path) -> dict:
    """The manifest of a pack, given its folder or its manifest file (checked, not resolved)."""
    path = Path(path)
    if not path.exists():
        raise SnhcError(f"{path}: no such pack folder or file")
    file = _inside(path, MANIFEST, "manifest") if path.is_dir() else path
    if not file.is_file():
        raise SnhcError(f"{path}: not a content pack (no {MANIFEST})")
    if file.stat().st_size > MAX_MANIFEST_BYTES:
        raise SnhcError(f"{file}: not a manifest (over {MAX_MANIFEST_BYTES} bytes)")
    try:
        manifest = json.loads(file.read_text(encoding="utf-8"))
    except OSError as exc:
        raise SnhcError(f"{file}: cannot read: {exc.strerror or exc}") from None
    except RecursionError:  # 100,000 nested '[': json's parser recurses
        raise SnhcError(f"{file}: not a valid manifest (nested too deeply)") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        hint = "" if file.suffix == ".json" else " (a model file? `snhc convert` makes a pack)"
        raise SnhcError(f"{file}: not a valid manifest ({exc}){hint}") from exc
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise SnhcError(f"{file}: not a content pack manifest (format is not {FORMAT!r})")
    if manifest.get("version") != VERSION:
        raise SnhcError(f"{file}: pack version {manifest.get('version')!r} is not {VERSION}")
    if not isinstance(manifest.get("body"), str):
        raise SnhcError(f"{file}: the manifest names no body file")
    return manifest


def _inside(folder: Path, name: str, what: str = "body file") -> Path:
    """The file `name` of the pack in `folder`, refused unless it lies inside the folder after
    resolving links (the rule Inline follows): a manifest must not reach /etc/passwd or the
    BDP file of another pack, nor be a link to them."""
    root = folder.resolve()
    try:
        target = (root / name).resolve()
    except (OSError, ValueError) as exc:  # a NUL byte, a link loop
        raise SnhcError(f"{folder / MANIFEST}: bad {what} name {name!r} ({exc})") from None
    if root not in target.parents:
        raise SnhcError(f"{folder / MANIFEST}: refused {what} {name!r}: it leaves the pack "
                        "folder")
    return target


def load_pack(path: str | Path) -> Body:
    """The Body of a pack: its folder, its manifest file, or a bare .bdp file."""
    path = Path(path)
    if path.suffix.lower() == ".bdp":
        if not path.is_file():
            raise SnhcError(f"{path}: no such BDP file")
        return read_bdp(path)
    manifest = read_manifest(path)
    folder = path if path.is_dir() else path.parent
    body_file = _inside(folder, manifest["body"])
    if not body_file.is_file():
        raise SnhcError(f"{body_file}: the BDP file named by the pack manifest is missing")
    body = read_bdp(body_file)
    stale = {k: (v, manifest.get(k)) for k, v in summary(body).items() if manifest.get(k) != v}
    if stale:
        detail = ", ".join(f"{k} {a} (manifest: {b})" for k, (a, b) in stale.items())
        raise SnhcError(f"{folder}: the manifest does not match its BDP file ({detail})")
    if manifest.get("lod") is not None:  # packs made before levels of detail have none
        if not isinstance(manifest["lod"], str):
            raise SnhcError(f"{folder / MANIFEST}: 'lod' must name the levels file")
        lod_file = _inside(folder, manifest["lod"], "levels file")
        if not lod_file.is_file():
            raise SnhcError(f"{lod_file}: the levels file named by the pack manifest is missing")
        body.lods = read_lods(lod_file, body)
    return body
