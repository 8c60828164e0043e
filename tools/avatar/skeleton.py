"""The avatar's skeleton: every H-Anim 1.1 joint that MPEG-4 BAPs drive, plus the eyeballs
and the ten finger/thumb tip sites, at the H-Anim default joint centres (M. Beitler's table
from Badler's anthropometry, as reproduced by Greta's skeleton and the Web3D LOA3 example)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# H-Anim 1.1 default joint centres in metres (body frame: +Y up, facing +Z, +X = left).
# name, parent ("-" for the root), x y z; "site" marks an end point rather than a joint.
HANIM_DEFAULT_CENTRES = """
HumanoidRoot         -                    0.0000 0.8240  0.0277
sacroiliac           HumanoidRoot         0.0000 0.9149  0.0016
vl5                  HumanoidRoot         0.0000 1.0568 -0.0776
vl4                  vl5                  0.0000 1.0925 -0.0787
vl3                  vl4                  0.0000 1.1276 -0.0796
vl2                  vl3                  0.0000 1.1546 -0.0800
vl1                  vl2                  0.0000 1.1912 -0.0805
vt12                 vl1                  0.0000 1.2278 -0.0808
vt11                 vt12                 0.0000 1.2679 -0.0810
vt10                 vt11                 0.0000 1.2848 -0.0822
vt9                  vt10                 0.0000 1.3126 -0.0838
vt8                  vt9                  0.0000 1.3382 -0.0845
vt7                  vt8                  0.0000 1.3625 -0.0833
vt6                  vt7                  0.0000 1.3866 -0.0800
vt5                  vt6                  0.0000 1.4266 -0.0745
vt4                  vt5                  0.0000 1.4484 -0.0675
vt3                  vt4                  0.0000 1.4747 -0.0570
vt2                  vt3                  0.0000 1.4925 -0.0484
vt1                  vt2                  0.0000 1.4925 -0.0364
vc7                  vt1                  0.0000 1.5106 -0.0278
vc6                  vc7                  0.0000 1.5331 -0.0120
vc5                  vc6                  0.0000 1.5494 -0.0059
vc4                  vc5                  0.0000 1.5636 -0.0061
vc3                  vc4                  0.0000 1.5774 -0.0080
vc2                  vc3                  0.0000 1.5902 -0.0080
vc1                  vc2                  0.0000 1.6118 -0.0011
skullbase            vc1                  0.0000 1.6183  0.0259
l_eyeball_joint      skullbase            0.0280 1.6305  0.0533
r_eyeball_joint      skullbase           -0.0280 1.6305  0.0533
l_sternoclavicular   vt1                  0.0760 1.4474 -0.0307
l_acromioclavicular  l_sternoclavicular   0.0902 1.4155 -0.0378
l_shoulder           l_acromioclavicular  0.1973 1.4281 -0.0302
l_elbow              l_shoulder           0.2015 1.1262 -0.0597
l_wrist              l_elbow              0.2025 0.8568 -0.0498
l_thumb1             l_wrist              0.1965 0.8376 -0.0450
l_thumb2             l_thumb1             0.1996 0.8251  0.0015
l_thumb3             l_thumb2             0.1959 0.8104  0.0306
l_thumb_distal_tip   l_thumb3             0.1964 0.8004  0.0643  site
l_index0             l_wrist              0.2027 0.7929 -0.0195
l_index1             l_index0             0.2027 0.7720 -0.0195
l_index2             l_index1             0.2020 0.7267 -0.0162
l_index3             l_index2             0.2011 0.7043 -0.0150
l_index_distal_tip   l_index3             0.2046 0.6757 -0.0157  site
l_middle0            l_wrist              0.2038 0.7934 -0.0445
l_middle1            l_middle0            0.2038 0.7723 -0.0445
l_middle2            l_middle1            0.2016 0.7178 -0.0418
l_middle3            l_middle2            0.2005 0.6916 -0.0409
l_middle_distal_tip  l_middle3            0.2035 0.6632 -0.0404  site
l_ring0              l_wrist              0.2017 0.7923 -0.0709
l_ring1              l_ring0              0.2017 0.7719 -0.0709
l_ring2              l_ring1              0.1986 0.7192 -0.0693
l_ring3              l_ring2              0.1974 0.6951 -0.0683
l_ring_distal_tip    l_ring3              0.2000 0.6652 -0.0670  site
l_pinky0             l_wrist              0.1992 0.7970 -0.0952
l_pinky1             l_pinky0             0.1992 0.7770 -0.0952
l_pinky2             l_pinky1             0.1968 0.7357 -0.0940
l_pinky3             l_pinky2             0.1958 0.7182 -0.0933
l_pinky_distal_tip   l_pinky3             0.1984 0.6914 -0.0928  site
r_sternoclavicular   vt1                 -0.0760 1.4474 -0.0307
r_acromioclavicular  r_sternoclavicular  -0.0902 1.4155 -0.0378
r_shoulder           r_acromioclavicular -0.1973 1.4281 -0.0302
r_elbow              r_shoulder          -0.2015 1.1262 -0.0597
r_wrist              r_elbow             -0.2025 0.8568 -0.0498
r_thumb1             r_wrist             -0.1965 0.8376 -0.0450
r_thumb2             r_thumb1            -0.1996 0.8251  0.0015
r_thumb3             r_thumb2            -0.1959 0.8104  0.0306
r_thumb_distal_tip   r_thumb3            -0.1964 0.8004  0.0643  site
r_index0             r_wrist             -0.2027 0.7929 -0.0195
r_index1             r_index0            -0.2027 0.7720 -0.0195
r_index2             r_index1            -0.2020 0.7267 -0.0162
r_index3             r_index2            -0.2011 0.7043 -0.0150
r_index_distal_tip   r_index3            -0.2046 0.6757 -0.0157  site
r_middle0            r_wrist             -0.2038 0.7934 -0.0445
r_middle1            r_middle0           -0.2038 0.7723 -0.0445
r_middle2            r_middle1           -0.2016 0.7178 -0.0418
r_middle3            r_middle2           -0.2005 0.6916 -0.0409
r_middle_distal_tip  r_middle3           -0.2035 0.6632 -0.0404  site
r_ring0              r_wrist             -0.2017 0.7923 -0.0709
r_ring1              r_ring0             -0.2017 0.7719 -0.0709
r_ring2              r_ring1             -0.1986 0.7192 -0.0693
r_ring3              r_ring2             -0.1974 0.6951 -0.0683
r_ring_distal_tip    r_ring3             -0.2000 0.6652 -0.0670  site
r_pinky0             r_wrist             -0.1992 0.7970 -0.0952
r_pinky1             r_pinky0            -0.1992 0.7770 -0.0952
r_pinky2             r_pinky1            -0.1968 0.7357 -0.0940
r_pinky3             r_pinky2            -0.1958 0.7182 -0.0933
r_pinky_distal_tip   r_pinky3            -0.1984 0.6914 -0.0928  site
l_hip                sacroiliac           0.0950 0.9171  0.0029
l_knee               l_hip                0.0867 0.4913  0.0318
l_ankle              l_knee               0.0801 0.0712 -0.0766
l_subtalar           l_ankle              0.0801 0.0000 -0.0368
l_midtarsal          l_subtalar           0.0801 0.0000  0.0368
l_metatarsal         l_midtarsal          0.0801 0.0039  0.0732
r_hip                sacroiliac          -0.0950 0.9171  0.0029
r_knee               r_hip               -0.0867 0.4913  0.0318
r_ankle              r_knee              -0.0801 0.0712 -0.0766
r_subtalar           r_ankle             -0.0801 0.0000 -0.0368
r_midtarsal          r_subtalar          -0.0801 0.0000  0.0368
r_metatarsal         r_midtarsal         -0.0801 0.0039  0.0732
"""


@dataclass(frozen=True)
class JointDef:
    name: str
    parent: str | None
    center: tuple[float, float, float]
    site: bool


def skeleton() -> list[JointDef]:
    """The default joints and sites, parents before children."""
    out = []
    for line in HANIM_DEFAULT_CENTRES.strip().splitlines():
        name, parent, x, y, z, *kind = line.split()
        centre = (float(x), float(y), float(z))
        out.append(JointDef(name, None if parent == "-" else parent, centre, kind == ["site"]))
    return out


CENTRES = {j.name: np.array(j.center) for j in skeleton()}

