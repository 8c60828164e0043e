"""Author the project's own default avatar and build its content pack.

`python -m snhc.tools.make_avatar` writes `content/default/avatar.wrl`, an H-Anim 1.1 humanoid as a
VRML 2.0 file (the Humanoid, Joint, Segment and Site PROTOs are declared in the file), then
converts it with the same pipeline as any other model (`content.convert.convert`) into the
pack `content/default/avatar`.

The skeleton is every H-Anim 1.1 joint that MPEG-4 BAPs drive, plus the eyeballs and the ten
finger/thumb tip sites, at the H-Anim default joint centres (M. Beitler's table from Badler's
anthropometry, as reproduced by Greta's skeleton and the Web3D LOA3 example).
The skin is made of smooth closed surfaces (lofts of superellipses, tapered capsules,
ellipsoids) authored in the global body frame inside the Joint each piece moves with, as
H-Anim requires: a 1.75 m figure in a T-shirt, trousers and shoes. The parts live in
`tools/avatar/` (skeleton, surfaces, figure, vrml); this module writes the files.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from snhc.content.model import Body, Joint, Material, Segment
from snhc.tools.avatar.figure import LICENCE, MATERIALS, NAME, Piece, figure
from snhc.tools.avatar.skeleton import CENTRES, skeleton
from snhc.tools.avatar.vrml import vrml_text

__all__ = ["CENTRES", "LICENCE", "NAME", "Piece", "build", "direct_body", "figure", "main",
           "skeleton", "vrml_text"]

HERE = Path(__file__).resolve().parent.parent
WRL_PATH = HERE / "content" / "default" / "avatar.wrl"
PACK_PATH = HERE / "content" / "default" / "avatar"

# --- the Body, built directly (the converter's output is the real pack) --------------------


def direct_body(pieces: list[Piece]) -> Body:
    """The avatar as a Body without going through VRML (for tests and previews)."""
    defs = [j for j in skeleton() if not j.site]
    index = {j.name: i for i, j in enumerate(defs)}
    joints = [Joint(j.name, index[j.parent] if j.parent else -1, np.array(j.center))
              for j in defs]
    names = list(MATERIALS)
    materials = [Material(n, diffuse=d, specular=s, shininess=sh, ambient_intensity=0.3)
                 for n, (d, s, sh) in MATERIALS.items()]
    segments = []
    for p in pieces:
        for k, (mat, mesh) in enumerate(p.shapes):
            name = p.name if k == 0 else f"{p.name}.{k + 1}"  # as content.hanim names them
            segments.append(Segment(name, index[p.joint], names.index(mat),
                                    mesh.positions.astype(np.float32),
                                    mesh.normals.astype(np.float32),
                                    mesh.triangles.astype(np.uint32),
                                    mesh.face_normals.astype(np.float32)))
    return Body(NAME, joints, segments, materials, 1.0,
                {"source": "tools/make_avatar.py", "licence": LICENCE})


# --- main ------------------------------------------------------------------------------------


def build(wrl_path: Path = WRL_PATH, pack_path: Path = PACK_PATH) -> Body:
    """Write the VRML file, convert it through the pipeline and save the pack."""
    from snhc.content.convert import convert
    from snhc.content.pack import save_pack

    wrl_path.parent.mkdir(parents=True, exist_ok=True)
    wrl_path.write_text(vrml_text(figure()), encoding="utf-8")
    conversion = convert(wrl_path)
    body = conversion.body
    body.provenance.setdefault("license", LICENCE)
    save_pack(body, pack_path)
    return body


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m snhc.tools.make_avatar", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--wrl", type=Path, default=WRL_PATH, help="VRML file to write")
    parser.add_argument("--pack", type=Path, default=PACK_PATH, help="pack folder to write")
    args = parser.parse_args(argv)
    body = build(args.wrl, args.pack)
    tris = sum(len(s.triangles) for s in body.segments)
    print(f"{args.wrl}: {len(body.joints)} joints, {len(body.segments)} segments, {tris} triangles")
    print(f"pack: {args.pack}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
