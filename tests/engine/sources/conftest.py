"""A joint graph of the H-Anim 1.1 default skeleton (real centres from shared/data/spec)."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from snhc.content.model import Body, Joint


@pytest.fixture(scope="module")
def hanim_graph(shared_data):
    from snhc.engine.pose import JointGraph

    rows = [r for r in csv.DictReader(open(shared_data / "spec" / "hanim_joints.csv"))
            if r["type"] == "joint"]
    index = {r["name"]: i for i, r in enumerate(rows)}
    joints = [Joint(r["name"], index[r["parent"]] if r["parent"] else -1,
                    np.array([float(v) for v in r["default_center_m"].split()]))
              for r in rows]
    return JointGraph.from_body(Body("hanim-default", joints, [], []))
