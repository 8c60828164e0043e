"""Body → vertex buffer: rigid segments get weight 1 on their joint; skins keep 4 influences."""

from __future__ import annotations

import numpy as np
import pytest
from boxbodies import GREEN, RED, box_humanoid

from snhc.content.model import Body, Material
from snhc.engine.render.mesh import VERTEX_DTYPE, material_table, mesh_data


def test_segments_are_concatenated_with_offset_indices():
    body = box_humanoid()
    data = mesh_data(body)
    assert len(data.vertices) == 24 * len(body.segments)
    assert len(data.indices) == 36 * len(body.segments)
    # Triangle k of segment s indexes into that segment's own vertices.
    for s, seg in enumerate(body.segments):
        tri = data.indices[36 * s: 36 * (s + 1)].reshape(-1, 3)
        assert (tri == seg.triangles + 24 * s).all()
        got = data.vertices["position"][tri[0]]
        assert got == pytest.approx(seg.positions[seg.triangles[0]])


def test_rigid_vertices_have_weight_one_on_their_joint():
    body = box_humanoid()
    v = mesh_data(body).vertices
    arm = body.segments[3]  # l_upperarm
    rows = v[24 * 3: 24 * 4]
    assert (rows["joints"][:, 0] == arm.joint).all()
    assert (rows["weights"] == [1, 0, 0, 0]).all()
    assert (rows["material"] == GREEN).all()
    assert VERTEX_DTYPE.itemsize == 60


def test_skin_weights_are_kept_and_renormalised():
    body = box_humanoid()
    seg = body.segments[0]
    seg.skin_joints = np.tile(np.array([1, 3, 0, 0], np.uint16), (24, 1))
    seg.skin_weights = np.tile(np.array([0.3, 0.3, 0, 0], np.float32), (24, 1))
    v = mesh_data(body).vertices[:24]
    assert (v["joints"] == [1, 3, 0, 0]).all()
    assert v["weights"] == pytest.approx(np.tile([0.5, 0.5, 0, 0], (24, 1)))


def test_material_table_rows():
    m = Material("skin", diffuse=(0.8, 0.6, 0.5), specular=(0.1, 0.1, 0.1),
                 emissive=(0.0, 0.1, 0.0), ambient_intensity=0.3, shininess=0.4,
                 transparency=0.25)
    t = material_table([m])
    assert t.shape == (1, 4, 4)
    assert t[0] == pytest.approx(np.array([[0.8, 0.6, 0.5, 0.3], [0.1, 0.1, 0.1, 0.4],
                                           [0.0, 0.1, 0.0, 0.75], [0.0, 0.0, 0.0, 0.5]]))
    assert material_table([]).shape == (1, 4, 4)  # a default so index 0 is valid


def test_a_vertex_bound_to_a_missing_joint_is_refused():
    body = box_humanoid()
    body.segments[0].joint = 99
    with pytest.raises(ValueError, match="joint"):
        mesh_data(body)
    with pytest.raises(ValueError, match="no joints"):
        mesh_data(Body("empty", [], [], []))


def test_see_through_segments_go_last():
    body = box_humanoid()
    body.materials[RED] = Material("glass", diffuse=(0.9, 0.1, 0.1), transparency=0.5)
    data = mesh_data(body)
    reds = [s for s in body.segments if s.material == RED]
    assert data.opaque_indices == len(data.indices) - 36 * len(reds)
    tail = data.indices[data.opaque_indices:]
    assert (data.vertices["material"][tail] == RED).all()
    assert (data.vertices["material"][data.indices[:data.opaque_indices]] != RED).all()


def test_a_segment_with_a_missing_material_is_refused():
    body = box_humanoid()
    body.segments[0].material = 7
    with pytest.raises(ValueError, match="material"):
        mesh_data(body)
