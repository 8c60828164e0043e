"""Describe a content pack or an avatar: its humanoid, counts, joints, segments, provenance.

PACK is anything --body takes: a pack folder, its manifest.json, a .bdp file, a .wrl/.x3d model
(converted on the fly, as `snhc convert` would) or a rigged .glb/.gltf/.vrm avatar; for
an avatar it also says which rig names were mapped onto which H-Anim joints, which joints were
merged into their parents, how the file's frame was turned and how far each limb was swung
from the bind pose onto the H-Anim default pose (docs/avatars.md).

examples:
  snhc info packs/nancy
  snhc info ../shared/data/avatars/Michelle.glb
  snhc info ../shared/data/vrml/nancy_3name3d_v1.2b.wrl
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from snhc.content.printable import printable


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("pack", type=Path,
                        help="pack folder, manifest.json, .bdp file, .wrl/.x3d model or "
                             ".glb/.gltf/.vrm avatar")
    parser.add_argument("--joints", action="store_true", help="list every joint and its centre")
    parser.add_argument("--segments", action="store_true", help="list every segment")


def describe(body, *, joints: bool = False, segments: bool = False) -> list[str]:
    """The lines `snhc info` prints for a Body."""
    lo, hi = body.bounds()
    skinned = sum(1 for s in body.segments if s.skin_joints is not None)
    # H-Anim segments are the rigid meshes; the converter splits a segment with several
    # materials into meshes NAME, NAME.2, ... (seamless skins are meshes of no segment)
    hanim_segments = {
        re.sub(r"\.\d+$", "", s.name) for s in body.segments if s.skin_joints is None
    }
    textured = sum(1 for m in body.materials if m.texture is not None)
    lines = [
        f"humanoid   {body.name}",
        f"joints     {len(body.joints)}",
        f"segments   {len(hanim_segments)} ({len(body.segments)} meshes, {skinned} skinned)",
        f"materials  {len(body.materials)}" + (f" ({textured} textured)" if textured else ""),
        f"vertices   {sum(len(s.positions) for s in body.segments)}",
        f"triangles  {sum(len(s.triangles) for s in body.segments)}",
        "bounds     "
        + " ".join(f"{v:.4f}" for v in lo)
        + "  ..  "
        + " ".join(f"{v:.4f}" for v in hi),
        f"units      {body.metres_per_unit:g} m per unit; fit scale {body.fit_scale():.4f}",
    ]
    mapped = [j for j in body.joints if j.source_name]
    if mapped:
        lines.append("mapped     " + ", ".join(f"{j.source_name}->{j.name}" for j in mapped))
    for key, value in body.provenance.items():
        lines.append(f"{key:<10} {value}" if len(key) < 11 else f"{key}: {value}")
    if joints:
        lines.append("joints:")
        for j in body.joints:
            parent = body.joints[j.parent].name if j.parent >= 0 else "-"
            c = " ".join(f"{v:.4f}" for v in j.center)
            lines.append(f"  {j.name:<22} parent {parent:<22} centre {c}")
    if segments:
        lines.append("segments:")
        for s in body.segments:
            kind = "skinned" if s.skin_joints is not None else "rigid"
            lines.append(
                f"  {s.name:<22} joint {body.joints[s.joint].name:<22} "
                f"{len(s.positions):>6} v {len(s.triangles):>6} t  {kind}"
            )
    return lines


def run(args: argparse.Namespace) -> int:
    from snhc.content.gltf import is_avatar_file, load_avatar
    from snhc.content.load import load_body
    from snhc.tools.commands.inputs import report

    if is_avatar_file(args.pack):  # the avatar reader, for its report of the rig mapping
        avatar = load_avatar(args.pack)
        found = tuple(avatar.diagnostics)
        lines = describe(avatar.body, joints=args.joints, segments=args.segments)
        lines[1:1] = avatar.report()
    else:  # what --body takes: a pack, or a model converted on the fly
        body = load_body(args.pack)
        found = body.diagnostics
        lines = describe(body, joints=args.joints, segments=args.segments)
    print("\n".join(printable(line) for line in lines))  # a pack's text may hold escapes
    report(found, args)  # warnings on stderr, as every command prints them
    return 0
