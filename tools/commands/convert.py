"""Convert a VRML 2.0 / X3D H-Anim model into a content pack.

Reads MODEL (.wrl or .x3d, gzipped or not), finds the humanoid's joints, segments and sites,
maps non-standard joint names onto the H-Anim ones, flattens the geometry into the body frame
and writes a content pack folder. Prints what was found: joints, segments, vertices,
triangles, the names that were mapped, and any warnings (materials clamped into range, points
out of range, joint centres far from their geometry). OUTPUT may be new, empty or an existing
pack; another non-empty folder is refused unless --force. A model that converts to nothing to
draw (no triangles: joe, nana and surprise Inline their geometry from BParts/*.wrl files that
must lie beside them) is an error naming the missing files, and nothing is written, unless
--skeleton-only asks for the pack of its skeleton alone (BVH export, joint positions, VMC).

example:
  snhc convert ../shared/data/vrml/nancy_3name3d_v1.2b.wrl -o packs/nancy
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from snhc.content.errors import SnhcError
from snhc.content.printable import printable

# Files above this size show progress lines while they convert.
_PROGRESS_BYTES = 1 << 20
_SHOWN = 12  # warnings listed without --verbose


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", type=Path, help="the .wrl, .wrl.gz, .x3d or .x3d.gz model")
    parser.add_argument("-o", "--output", type=Path, required=True, help="pack folder to write")
    parser.add_argument("-q", "--quiet", action="store_true", help="print only errors")
    parser.add_argument(
        "-v", "--verbose", action="store_true", help=f"list all warnings, not just {_SHOWN}"
    )
    parser.add_argument(
        "--progress", action="store_true", help="show progress even for a small file"
    )
    parser.add_argument(
        "--force", action="store_true",
        help="write into OUTPUT even if it is a non-empty folder that is not a content pack",
    )
    parser.add_argument(
        "--skeleton-only", action="store_true",
        help="write the pack even if the model has nothing to draw (the skeleton alone)",
    )
    parser.add_argument(
        "--fit-centres", action="store_true",
        help="move joint centres that lie far from their parent and their geometry next to "
        "that geometry (convert warns about them either way)",
    )


def _progress(message: str) -> None:
    print(f"  ... {message}", file=sys.stderr, flush=True)


def summary_lines(conv, verbose: bool = False) -> list[str]:
    """The human-readable report of a Conversion (text from the file escaped: no terminal
    escape sequence of a model reaches the terminal)."""
    return [printable(line) for line in _summary(conv, verbose)]


def _summary(conv, verbose: bool) -> list[str]:
    s, body = conv.stats, conv.body
    lines = [
        f"{conv.source.name if conv.source else body.name}: humanoid {body.name!r}",
        f"  joints     {s['joints']}",
        f"  segments   {s['segments']} ({s['pieces']} meshes, {s['skinned']} skinned)",
        f"  sites      {s['sites']}",
        f"  vertices   {s['vertices']}",
        f"  triangles  {s['triangles']}",
        f"  materials  {s['materials']}",
        f"  height     {s['height']:.3f} model units (fit scale {s['fit_scale']:.3f})",
    ]
    if conv.mapped:
        lines.append(f"  mapped names ({len(conv.mapped)}):")
        lines += [f"    {src} -> {std}" for src, std in sorted(conv.mapped.items())]
    found = conv.diagnostics
    if found:
        lines.append(f"  warnings ({len(found)}):")
        shown = found if verbose else found[:_SHOWN]
        lines += [f"    {w}" for w in shown]
        if len(shown) < len(found):
            lines.append(f"    ... and {len(found) - len(shown)} more (--verbose)")
    rights = body.provenance.get("copyright") or body.provenance.get("license")
    if rights:
        lines.append(f"  rights     {rights}")
    return lines


def run(args: argparse.Namespace) -> int:
    from snhc.content.convert import convert
    from snhc.content.pack import check_output, save_pack

    check_output(args.output, force=args.force, inputs=[args.model])  # before the work
    big = args.model.is_file() and args.model.stat().st_size > _PROGRESS_BYTES
    show = (args.progress or big) and not args.quiet
    conv = convert(args.model, progress=_progress if show else None,
                   fit_centres=args.fit_centres)
    if not conv.stats["triangles"] and not args.skeleton_only:
        raise SnhcError(nothing_to_draw(args.model, conv))
    if show:
        _progress(f"writing {args.output}")
    folder = save_pack(conv.body, args.output, force=args.force)
    if not args.quiet:
        print("\n".join(summary_lines(conv, args.verbose)))
        print(f"wrote {printable(str(folder))}")
    return 0


def nothing_to_draw(model: Path, conv) -> str:
    """The one line for a model with no triangles, naming the Inline files it lacks."""
    from snhc.content.hanim.extract import missing_list

    why = "it has no geometry the converter reads"
    if conv.missing:
        why = (f"{len(conv.missing)} Inline file(s) not loaded (not beside it, or refused: "
               f"see -v): {missing_list(conv.missing)}")
    return (f"{model}: nothing to draw ({conv.stats['joints']} joints, 0 triangles): {why}; "
            "nothing written (--skeleton-only writes the skeleton alone)")
