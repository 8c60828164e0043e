"""Triangulation, normals and primitives on hand-made geometry with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from snhc.content import geometry as g
from snhc.content.diagnostics import Diagnostic

# A unit cube: 8 corners, 6 quads wound counter-clockwise seen from outside.
CUBE = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
CUBE_FACES = [
    [0, 1, 3, 2],  # x = 0
    [4, 6, 7, 5],  # x = 1
    [0, 4, 5, 1],  # y = 0
    [2, 3, 7, 6],  # y = 1
    [0, 2, 6, 4],  # z = 0
    [1, 5, 7, 3],  # z = 1
]
CUBE_INDEX = [i for f in CUBE_FACES for i in [*f, -1]]


def _area(positions: np.ndarray, tris: np.ndarray) -> float:
    p0, p1, p2 = (positions[tris[:, k]] for k in range(3))
    return float(np.linalg.norm(np.cross(p1 - p0, p2 - p0), axis=1).sum() / 2)


def _outward(mesh: g.Mesh, centre: np.ndarray) -> bool:
    centroids = mesh.positions[mesh.triangles].mean(axis=1)
    return bool((np.einsum("ij,ij->i", centroids - centre, mesh.face_normals) > 0).all())


def test_concave_polygon_is_triangulated_inside_itself():
    # An L shape (area 3) whose reflex corner (1, 1) defeats a fan from vertex 0... or 3.
    pts = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0], [1, 2, 0], [0, 2, 0]], float)
    for start in range(6):  # every rotation of the vertex order
        rolled = np.roll(pts, -start, axis=0)
        tris = g.triangulate_polygon(rolled)
        assert tris.shape == (4, 3)
        assert _area(rolled, tris) == pytest.approx(3.0)
        normals = g.face_normals(rolled, tris)
        assert np.allclose(normals, [0, 0, 1])  # same winding as the polygon


@settings(max_examples=40, deadline=None)
@given(
    st.integers(5, 14),
    st.floats(0.2, 0.9),
    st.floats(0, math.tau),
    st.sampled_from([(0, 0, 1), (1, 0, 0), (0.3, -0.5, 0.8)]),
)
def test_star_polygons_keep_their_area(n, inner, phase, axis):
    # A star with alternating radii is concave for every inner < cos(pi/n)... and still
    # triangulates into n*2 - 2 triangles covering exactly its area, in any plane.
    ang = phase + np.arange(2 * n) * math.pi / n
    radius = np.where(np.arange(2 * n) % 2 == 0, 1.0, inner)
    flat = np.stack([radius * np.cos(ang), radius * np.sin(ang), np.zeros(2 * n)], 1)
    shoelace = 0.5 * abs(
        np.sum(flat[:, 0] * np.roll(flat[:, 1], -1) - np.roll(flat[:, 0], -1) * flat[:, 1])
    )
    z = np.asarray(axis, float) / np.linalg.norm(axis)
    x = np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.9 else [1.0, 0, 0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    pts = flat @ np.stack([x, y, z])
    tris = g.triangulate_polygon(pts)
    assert len(tris) == 2 * n - 2
    assert _area(pts, tris) == pytest.approx(shoelace, rel=1e-9)
    assert np.allclose(g.face_normals(pts, tris), z, atol=1e-9)


def test_cube_flat_shading_splits_every_corner():
    mesh = g.indexed_face_set(CUBE, CUBE_INDEX, crease_angle=0.0)
    assert mesh.num_triangles == 12
    assert mesh.num_vertices == 24  # each corner has 3 faces with different normals
    assert _outward(mesh, np.full(3, 0.5))
    # Each vertex normal equals the face normal of every triangle using it.
    for t, n in zip(mesh.triangles, mesh.face_normals, strict=True):
        assert np.allclose(mesh.normals[t], n)
    assert set(mesh.source.tolist()) == set(range(8))


def test_cube_smooth_shading_averages_adjacent_faces():
    # creaseAngle above 90 degrees: one normal per corner, the mean of the triangle normals
    # around it; corner 0 touches 3 faces (x=0, y=0, z=0), each contributing its triangles.
    mesh = g.indexed_face_set(CUBE, CUBE_INDEX, crease_angle=math.pi)
    assert mesh.num_vertices == 8
    v0 = int(np.flatnonzero(mesh.source == 0)[0])
    n0 = mesh.normals[v0]
    assert np.all(n0 < 0)  # points away from the cube, into the (-,-,-) octant
    assert np.linalg.norm(n0) == pytest.approx(1.0)
    # the average of unit face normals of the triangles at corner 0
    at0 = np.flatnonzero((mesh.triangles == v0).any(axis=1))
    expect = mesh.face_normals[at0].sum(axis=0)
    assert np.allclose(n0, expect / np.linalg.norm(expect))


def test_crease_angle_keeps_sharp_edges_between_limits():
    # A hinge: two quads meeting at 60 degrees. Smoothed at a 90-degree crease, split at 30.
    h = math.radians(60)
    pts = np.array(
        [
            [0, 0, 0],
            [1, 0, 0],
            [1, 1, 0],
            [0, 1, 0],
            [1, 1 + math.cos(h), math.sin(h)],
            [0, 1 + math.cos(h), math.sin(h)],
        ],
        float,
    )
    index = [0, 1, 2, 3, -1, 3, 2, 4, 5, -1]
    smooth = g.indexed_face_set(pts, index, crease_angle=math.radians(90))
    sharp = g.indexed_face_set(pts, index, crease_angle=math.radians(30))
    assert smooth.num_vertices == 6  # shared edge vertices 2, 3 are welded
    assert sharp.num_vertices == 8  # and split here
    edge = smooth.normals[smooth.source == 2][0]
    f1, f2 = np.array([0, 0, 1.0]), g.face_normals(pts, np.array([[3, 2, 4]]))[0]
    assert np.dot(edge, f1) == pytest.approx(np.dot(edge, f2))  # halfway between the faces


def test_ccw_false_is_rewound_outward():
    reversed_index = [i for f in CUBE_FACES for i in [*f[::-1], -1]]
    mesh = g.indexed_face_set(CUBE, reversed_index, ccw=False)
    assert _outward(mesh, np.full(3, 0.5))


def test_explicit_normals_are_kept():
    # Per-face normals given in the file win over computed ones (even if "wrong").
    quad = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    normals = np.array([[0.0, 0.6, 0.8]])
    mesh = g.indexed_face_set(
        quad, [0, 1, 2, 3, -1], normals=normals, normal_index=[0], normal_per_vertex=False
    )
    assert np.allclose(mesh.normals, [0.0, 0.6, 0.8])
    assert np.allclose(mesh.face_normals, [0, 0, 1])
    # normalPerVertex with an explicit normalIndex
    vn = np.array([[0, 0, 2.0], [0, 1.0, 0]])
    mesh = g.indexed_face_set(quad, [0, 1, 2, 3, -1], normals=vn, normal_index=[0, 0, 1, 1, -1])
    by_src = {int(s): n for s, n in zip(mesh.source, mesh.normals, strict=True)}
    assert np.allclose(by_src[0], [0, 0, 1]) and np.allclose(by_src[2], [0, 1, 0])


def test_bad_faces_are_skipped_with_a_warning():
    warnings: list[Diagnostic] = []
    quad = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    mesh = g.indexed_face_set(quad, [0, 1, -1, 0, 1, 9, -1, 0, 1, 2], warnings=warnings)
    assert mesh.num_triangles == 1  # the last face has no trailing -1 and still counts
    assert any("skipped" in w.message for w in warnings)
    mesh = g.indexed_face_set(quad, [0, 1, 1, -1], warnings=warnings)
    assert mesh.num_triangles == 0
    assert any("degenerate" in w.message for w in warnings)


def test_a_star_of_256_corners_is_ear_clipped_and_a_bigger_polygon_is_fanned():
    def star(n):  # alternate radii 1 and 0.5: concave at every other corner
        ang = np.linspace(0, 2 * math.pi, n, endpoint=False)
        r = np.where(np.arange(n) % 2 == 0, 1.0, 0.5)
        return np.c_[r * np.cos(ang), r * np.sin(ang), np.zeros(n)]

    exact = 0.5 * 0.5 * 1.0 * math.sin(2 * math.pi / 256) * 256  # 256 triangles (centre, a, b)
    warnings: list[Diagnostic] = []
    mesh = g.indexed_face_set(star(256), [*range(256), -1], warnings=warnings)
    assert mesh.num_triangles == 254 and not warnings
    assert _area(mesh.positions, mesh.triangles) == pytest.approx(exact)
    big = g.indexed_face_set(star(258), [*range(258), -1], warnings=warnings)
    assert big.num_triangles > 200  # fanned from corner 0: some slivers are dropped
    assert [w.message for w in warnings] == [
        "1 polygon(s) of more than 256 vertices fanned from their first vertex (taken as convex)"]


def test_a_convex_polygon_of_any_size_is_fanned_in_bulk_without_a_warning():
    ang = np.linspace(0, 2 * math.pi, 1000, endpoint=False)
    circle = np.c_[np.cos(ang), np.sin(ang), np.zeros(1000)]
    warnings: list[Diagnostic] = []
    work = g.Work(limit=0)  # nothing to ear clip
    mesh = g.indexed_face_set(circle, [*range(1000), -1], warnings=warnings, work=work)
    assert mesh.num_triangles == 998 and not warnings
    assert _area(mesh.positions, mesh.triangles) == pytest.approx(500 * math.sin(ang[1]))
    assert np.allclose(mesh.face_normals, [0, 0, 1])
    assert set(mesh.triangles[:-1, 0]) == {999}  # the ear clipper's fan, from the last corner


def test_a_vertex_shared_by_too_many_faces_is_shaded_flat():
    n = 300  # a wavy fan of 300 triangles around vertex 0
    ang = np.linspace(0, 2 * math.pi, n, endpoint=False)
    pts = np.r_[[[0, 0, 0]], np.c_[np.cos(ang), np.sin(ang), 0.2 * np.sin(5 * ang)]]
    ring = 1 + np.arange(n)
    index = np.c_[np.zeros(n, int), ring, 1 + ring % n, -np.ones(n, int)].ravel()
    warnings: list[Diagnostic] = []
    mesh = g.indexed_face_set(pts, index, crease_angle=math.pi, warnings=warnings)
    assert [w.message for w in warnings] == [
        "1 vertex(es) shared by more than 256 faces shaded flat"]
    hub = np.flatnonzero(mesh.source == 0)
    assert len(hub) > 100  # split by face normal (faces with equal normals share one)
    for t in range(mesh.num_triangles):
        for v in mesh.triangles[t]:
            if mesh.source[v] == 0:
                assert np.allclose(mesh.normals[v], mesh.face_normals[t], atol=1e-6)
    # the rim vertices (2 faces each) are still smooth: one vertex each, averaged normals
    assert mesh.num_vertices == len(hub) + n


@pytest.mark.parametrize(
    ("mesh", "lo", "hi"),
    [
        (g.box((0.2, 0.4, 0.6)), (-0.1, -0.2, -0.3), (0.1, 0.2, 0.3)),
        (g.sphere(0.5), (-0.5, -0.5, -0.5), (0.5, 0.5, 0.5)),
        (g.cylinder(0.06, 0.1), (-0.06, -0.05, -0.06), (0.06, 0.05, 0.06)),
        (g.cone(0.3, 1.0), (-0.3, -0.5, -0.3), (0.3, 0.5, 0.3)),
    ],
)
def test_primitives_match_their_vrml_extents_and_face_out(mesh, lo, hi):
    assert np.allclose(mesh.positions.min(axis=0), lo, atol=1e-12)
    assert np.allclose(mesh.positions.max(axis=0), hi, atol=1e-12)
    assert _outward(mesh, np.zeros(3))
    assert np.allclose(np.linalg.norm(mesh.normals, axis=1), 1.0)
    # vertex normals agree with the faces around them
    dots = np.einsum("tij,tj->ti", mesh.normals[mesh.triangles], mesh.face_normals)
    assert (dots > 0).all()


def test_sphere_normals_are_radial():
    mesh = g.sphere(2.0)
    assert np.allclose(mesh.normals * 2.0, mesh.positions)


def test_transform_moves_points_and_keeps_winding_under_a_mirror():
    m = np.diag([2.0, 1.0, 1.0, 1.0])
    m[:3, 3] = (1, 2, 3)
    moved = g.box().transformed(m)
    assert np.allclose(moved.positions.min(axis=0), (-1, 1, 2))
    assert np.allclose(moved.positions.max(axis=0), (3, 3, 4))
    assert _outward(moved, np.array([1.0, 2, 3]))
    mirror = np.diag([-1.0, 1.0, 1.0, 1.0])
    assert _outward(g.box().transformed(mirror), np.zeros(3))


def test_concat_offsets_indices():
    a, b = g.box(), g.box().transformed(np.eye(4) + np.pad([[0, 0, 0, 5]], ((0, 3), (0, 0))))
    both = g.concat([a, b, g.empty_mesh()])
    assert both.num_vertices == 48 and both.num_triangles == 24
    assert both.triangles[12:].min() == 24


def test_smooth_mesh_keeps_shared_vertices_and_averages_face_normals():
    # An octahedron: every vertex normal is the mean of its four faces, i.e. radial.
    pos = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    tris = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                     [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    mesh = g.smooth_mesh(pos, tris)
    assert np.array_equal(mesh.positions, pos) and np.array_equal(mesh.triangles, tris)
    assert np.allclose(mesh.normals, pos)
    assert np.allclose(mesh.face_normals, np.sign(pos[tris].sum(axis=1)) / math.sqrt(3))
    assert np.array_equal(mesh.source, np.arange(6))
    assert np.array_equal(g.unit(np.array([0.0, 3.0, 4.0])), [0.0, 0.6, 0.8])


@pytest.mark.slow
def test_quads_in_bulk_match_the_ear_clipper_one_by_one():
    # Warped, planar, concave and grid-snapped quads (points on each other's edges: ties).
    rng = np.random.default_rng(7)
    flat = np.c_[rng.normal(size=(8000, 2)), np.zeros(8000)].reshape(-1, 4, 3)
    quads = np.concatenate([rng.normal(size=(2000, 4, 3)), flat,
                            np.round(rng.normal(size=(2000, 4, 3)) * 2) / 2,
                            np.round(flat * 2) / 2, np.zeros((5, 4, 3))])
    bulk = g.triangulate_quads(quads)
    one_by_one = np.stack([g.triangulate_polygon(q) for q in quads])
    assert np.array_equal(bulk, one_by_one)
    assert len({tuple(t.ravel()) for t in bulk}) == 4  # each first ear (one is the fan)


def test_ear_clipping_is_charged_to_the_files_budget():
    work = g.Work(limit=900)
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    mesh = g.indexed_face_set(square, [0, 1, 2, 3, -1], work=work)  # quads go free, in bulk
    assert mesh.num_triangles == 2 and work.spent == 0
    pentagon = np.array([[0, 0, 0], [1, 0, 0], [1.5, 1, 0], [0.5, 1.5, 0], [-0.5, 1, 0]])
    mesh = g.indexed_face_set(pentagon, [0, 1, 2, 3, 4, -1], work=work)  # convex: free
    assert mesh.num_triangles == 3 and work.spent == 0
    dented = pentagon.copy()
    dented[3] = [0.5, 0.5, 0]  # a reflex corner: ear clipped, and charged
    g.indexed_face_set(dented, [0, 1, 2, 3, 4, -1], work=work)
    assert work.spent == 400 + 2 * 45
    with pytest.raises(g.WorkLimit, match="980 ear-clipping units, over the file's 900"):
        g.indexed_face_set(dented, [0, 1, 2, 3, 4, -1], work=work)


def _convex_polygons(count: int, seed: int) -> list[np.ndarray]:
    """Convex polygons of 5 to 299 corners: on ellipses at random or even angles, either
    way round, planar or slightly warped, turned, scaled and moved at random."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        n = int(rng.integers(5, 30 if k % 10 else 300))
        ang = np.sort(rng.uniform(0, math.tau, n)) if k % 2 else np.linspace(0, math.tau, n, False)
        flat = np.c_[np.cos(ang) * rng.uniform(0.05, 3), np.sin(ang)][:: 1 if k % 3 else -1]
        warp = rng.normal(size=n) * (1e-3 if k % 5 == 0 else 0)
        turn = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        out.append(np.c_[flat, warp] @ turn * 10 ** rng.uniform(-3, 3)
                   + rng.normal(size=3) * 10 ** rng.uniform(-3, 3))
    return out


@pytest.mark.slow
def test_convex_polygons_in_bulk_match_the_ear_clipper_one_by_one():
    polygons = _convex_polygons(1500, seed=3)
    lengths = np.array([len(p) for p in polygons])
    convex = g.convex_polygons(np.concatenate(polygons), lengths)
    local, owner = g.fans(lengths[convex])
    taken = np.flatnonzero(convex)
    for k, f in enumerate(taken):
        assert np.array_equal(local[owner == k], g.triangulate_polygon(polygons[f]))
    even = np.arange(len(polygons)) % 2 == 0
    assert convex[even].mean() > 0.9 and convex[~even].mean() > 0.5  # the rest are clipped


def test_only_clearly_convex_polygons_go_in_bulk():
    square = [[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]]
    cases = {
        "convex": [[0, 0, 0], [1, 0, 0], [1.5, 1, 0], [0.5, 1.5, 0], [-0.5, 1, 0]],
        "reflex corner": [[0, 0, 0], [1, 0, 0], [1.5, 1, 0], [0.5, 0.5, 0], [-0.5, 1, 0]],
        "flat run": [*square[:1], [1, 0, 0], *square[1:]],
        "repeated corner": [*square[:2], square[1], *square[2:]],
        "wound twice": [[math.cos(a), math.sin(a), 0] for a in np.arange(5) * 4 * math.pi / 5],
        "nearly flat corner": [*square[:1], [1, -1e-9, 0], *square[1:]],
    }
    points = [np.array(p, float) for p in cases.values()]
    convex = g.convex_polygons(np.concatenate(points), np.array([len(p) for p in points]))
    assert convex.tolist() == [True, False, False, False, False, False]
