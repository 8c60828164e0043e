"""A joint graph of the H-Anim 1.1 default skeleton: the built-in avatar's joints (authored at the
H-Anim default centres), so these tests need no real data."""

from __future__ import annotations

import numpy as np
import pytest

from snhc.content.model import Body, Joint


@pytest.fixture(scope="module")
def hanim_graph():
    from snhc.content.pack import DEFAULT_PACK, load_pack
    from snhc.engine.pose import JointGraph

    avatar = load_pack(DEFAULT_PACK)
    joints = [Joint(j.name, j.parent, np.asarray(j.center) * avatar.metres_per_unit)
              for j in avatar.joints]
    return JointGraph.from_body(Body("hanim-default", joints, [], []))
