"""Scene → Body: find the H-Anim humanoid, its joints, segments and sites, and flatten the
geometry into the body (rest) frame.

The H-Anim nodes are read by their meaning, not through their PROTO bodies, so H-Anim 1.0/1.1
PROTOs, EXTERNPROTOs whose body is unavailable, and native X3D HAnim nodes all work alike:

* a Joint is a Transform (`translation`, `rotation`, `center`, `scale`, `scaleOrientation`);
  its centre in the body frame is `parent · (translation + center)`, which covers both the
  1.1 style (global `center`, as Nancy and joe) and the parent-relative style (SphereMan puts
  the offset in `translation`);
* a Segment is a Group whose geometry, through every nested Transform, LOD, Switch, Inline
  and Site, is flattened into the body frame and bound to the nearest enclosing Joint;
* a Site is a Transform: its geometry belongs to the segment that holds it;
* an X3D/HAnim 2001 seamless skin (`skinCoord` + `skin` on the Humanoid, `skinCoordIndex` and
  `skinCoordWeight` on the joints) becomes skinned segments with up to four weights a vertex.

Joint names are resolved through `content.names`; every renaming is reported in `mapped`.
The modules, one concern each: `nodes` (node kinds, field values, transforms), `humanoid`
(finding it), `walk` (joints, segments, sites), `naming`, `shapes` (a Shape's mesh and
material), `skin`, `segments` (records → Body segments), `extract` (the whole).
See docs/hanim-extraction.md.
"""

from snhc.content.hanim.extract import Extraction, extract
from snhc.content.hanim.humanoid import find_humanoids
from snhc.content.hanim.nodes import rotation_matrix, transform_matrix
from snhc.content.hanim.walk import Site

__all__ = [
    "Extraction", "Site", "extract", "find_humanoids", "rotation_matrix", "transform_matrix",
]
