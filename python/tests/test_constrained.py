"""Constrained Delaunay triangulations (breaklines) from Python: the same triangles as
Shewchuk's Triangle with switches ``pc`` (PSLG, convex hull kept, no Steiner points) on
general-position inputs, the exact validator with constraints, the per-half-edge
``constrained`` flags, and the typed errors."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import tingrow
from conftest import reference_triangle, triangle_set, uniform


def segments(points, seed, keep=0.3):
    """Non-crossing segments: some edges of the triangulation of a random half of the points."""
    rng = np.random.default_rng(seed)
    subset = np.flatnonzero(rng.random(len(points)) < 0.5)
    sub = tingrow.triangulate(points[subset])
    t = sub.triangles
    edges = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    edges = np.unique(np.sort(edges, axis=1), axis=0)
    chosen = edges[rng.random(len(edges)) < keep]
    return subset[chosen]


def coordinate_set(points, triangles):
    return {
        tuple(sorted(tuple(map(float, points[v])) for v in tri)) for tri in np.asarray(triangles)
    }


def assert_cdt(points, tri, constraints):
    report = tingrow.check(points, tri.triangles, constraints=constraints)
    assert report.is_valid(), str(report)


@pytest.mark.parametrize("n, seed", [(50, 1), (500, 2), (5000, 3)])
def test_same_triangles_as_triangle_pc(n, seed):
    points = uniform(n, seed)
    segs = segments(points, seed)
    assert len(segs) > 0
    tri = tingrow.triangulate(points, constraints=segs)
    assert_cdt(points, tri, segs)
    with reference_triangle() as triangle:
        ref = triangle.triangulate({"vertices": points, "segments": segs}, "pcQ")
    assert len(ref["vertices"]) == n  # no Steiner points
    assert coordinate_set(points, tri.triangles) == coordinate_set(ref["vertices"], ref["triangles"])
    # The plain Delaunay triangulation differs: the constraints changed something.
    plain = tingrow.triangulate(points)
    assert triangle_set(plain.triangles) != triangle_set(tri.triangles)
    assert not tingrow.check(points, plain.triangles, constraints=segs).is_valid()


def test_constrained_flags_mark_exactly_the_segments():
    points = uniform(2000, 5)
    segs = segments(points, 5)
    tri = tingrow.triangulate(points, constraints=segs)
    flags = tri.constrained
    assert flags.dtype == np.bool_ and flags.shape == tri.halfedges.shape
    flat = tri.triangles.reshape(-1)
    nxt = np.arange(len(flat)) - np.arange(len(flat)) % 3 + (np.arange(len(flat)) + 1) % 3
    marked = {tuple(sorted((int(flat[e]), int(flat[nxt[e]])))) for e in np.flatnonzero(flags)}
    assert marked == {tuple(sorted(map(int, s))) for s in segs}
    inner = tri.halfedges >= 0
    assert np.array_equal(flags[inner], flags[tri.halfedges[inner]])
    # Without constraints: all false, one per half-edge.
    plain = tingrow.triangulate(points)
    assert plain.constrained.shape == plain.halfedges.shape and not plain.constrained.any()


def test_same_result_for_threads_and_shuffled_input():
    points = uniform(3000, 8)
    segs = segments(points, 8)
    one = tingrow.triangulate(points, constraints=segs)
    two = tingrow.triangulate(points, constraints=segs, threads=2)
    assert triangle_set(one.triangles) == triangle_set(two.triangles)
    perm = np.random.default_rng(9).permutation(len(points))
    inverse = np.empty_like(perm)
    inverse[perm] = np.arange(len(perm))
    shuffled = tingrow.triangulate(points[perm], constraints=inverse[segs[::-1, ::-1]])
    assert coordinate_set(points[perm], shuffled.triangles) == coordinate_set(points, one.triangles)


def test_a_segment_through_points_is_split():
    points = np.array([[x, y] for y in range(4) for x in range(4)], dtype=float)
    # The diagonal passes through points 5 and 10, the top row through 13 and 14.
    tri = tingrow.triangulate(points, constraints=[[0, 15], [12, 15]])
    assert_cdt(points, tri, [[0, 15], [12, 15]])
    assert int(tri.constrained.sum()) == 2 * 6 - 3  # the top row is on the hull: one side each
    # The two diagonals of a 4 x 4 grid cross between grid points.
    with pytest.raises(tingrow.ConstraintsCrossError):
        tingrow.triangulate(points, constraints=[[0, 15], [3, 12]])


def test_pickle_keeps_the_flags():
    points = uniform(200, 4)
    segs = segments(points, 4)
    tri = tingrow.triangulate(points, constraints=segs)
    back = pickle.loads(pickle.dumps(tri))
    assert np.array_equal(back.constrained, tri.constrained)
    assert np.array_equal(back.triangles, tri.triangles)


def test_errors():
    square = [[0, 0], [2, 0], [2, 2], [0, 2], [2, 2]]
    with pytest.raises(tingrow.ConstraintsCrossError) as e:
        tingrow.triangulate(square, constraints=[[0, 2], [1, 3]])
    assert (e.value.kind, e.value.first, e.value.second) == ("constraints-cross", (0, 2), (1, 3))
    assert "0 -> 2" in str(e.value) and "1 -> 3" in str(e.value)
    with pytest.raises(tingrow.ConstraintOutOfRangeError) as e:
        tingrow.triangulate(square, constraints=[[0, 1], [1, 9]])
    assert (e.value.constraint, e.value.index, e.value.points) == (1, 9, 5)
    with pytest.raises(tingrow.ZeroLengthConstraintError) as e:
        tingrow.triangulate(square, constraints=[[1, 1]])
    assert e.value.kind == "zero-length-constraint"
    with pytest.raises(tingrow.ZeroLengthConstraintError) as e:
        tingrow.triangulate(square, constraints=[[2, 4]])  # exact duplicates: one vertex
    assert (e.value.a, e.value.b) == (2, 4)
    assert isinstance(e.value, tingrow.TriangulationError)
    with pytest.raises(ValueError, match=r"constraints must be an array of shape \(k, 2\)"):
        tingrow.triangulate(square, constraints=[[0, 1, 2]])
    with pytest.raises(ValueError, match=r"constraints\[0, 1\] = -1"):
        tingrow.triangulate(square, constraints=[[0, -1]])
    with pytest.raises(TypeError):
        tingrow.triangulate(square, constraints=[[0.0, 1.0]])
    # An empty constraint list is no constraint.
    assert tingrow.triangulate(square, constraints=np.zeros((0, 2), dtype=np.int64)).triangles.shape == (2, 3)


def test_check_reports_an_uncovered_constraint():
    points = [[0, 0], [2, 0], [2, 2], [0, 2], [0.9, 0.9]]
    plain = tingrow.triangulate(points)
    report = tingrow.check(points, plain.triangles, constraints=[[1, 3]])
    assert not report.is_valid()
    assert report.problems[0].kind == "constraint-not-covered"
    assert report.problems[0].data["constraint"] == 0
    bad = tingrow.check(points, plain.triangles, constraints=[[1, 7]])
    assert bad.problems[0].kind == "constraint-out-of-range"


def street_grid(m, seed):
    """Two overlapping grids of block segments at different angles, with random points."""
    rng = np.random.default_rng(seed)
    pts = [rng.uniform(-1, m + 1, size=(4 * m * m, 2))]
    segs = []
    base = len(pts[0])
    for angle in (0.0, rng.uniform(0.1, 1.4)):
        c, s = np.cos(angle), np.sin(angle)
        i, j = np.meshgrid(np.arange(m + 1), np.arange(m + 1), indexing="ij")
        x, y = 0.8 * i.ravel(), 0.8 * j.ravel()
        pts.append(np.column_stack([c * x - s * y, s * x + c * y]) + rng.uniform(0, 0.5, 2))
        ids = base + np.arange((m + 1) ** 2).reshape(m + 1, m + 1)
        segs += [np.column_stack([ids[:-1].ravel(), ids[1:].ravel()]),
                 np.column_stack([ids[:, :-1].ravel(), ids[:, 1:].ravel()])]
        base += (m + 1) ** 2
    return np.concatenate(pts), np.concatenate(segs)


@pytest.mark.parametrize("m, seed", [(3, 1), (6, 2), (12, 3)])
def test_split_crossings_street_grid(m, seed):
    points, segs = street_grid(m, seed)
    with pytest.raises(tingrow.ConstraintsCrossError):
        tingrow.triangulate(points, constraints=segs)
    tri = tingrow.triangulate(points, constraints=segs, crossings="split")
    n, added = len(points), len(tri.added_points)
    assert added > 0
    # The shapes agree: points grows by the added vertices, every index is a row of it.
    assert tri.points.shape == (n + added, 2)
    assert np.array_equal(tri.points[:n], points)
    assert np.array_equal(tri.points[n:], tri.added_points)
    assert tri.vertex_of.shape == (n + added,)
    assert tri.triangles.max() < n + added
    assert tri.stats.constraints["added_vertices"] == added
    assert len(tri.segments) == tri.stats.constraints["pieces"] > len(segs)
    assert_cdt(tri.points, tri, tri.segments)
    # Every added vertex lies within the rounding of two of the original segments.
    a, b = points[segs[:, 0]], points[segs[:, 1]]
    d = b - a
    for p in tri.added_points:
        t = np.clip(((p - a) * d).sum(1) / (d * d).sum(1), 0, 1)
        dist = np.hypot(*(a + t[:, None] * d - p).T)
        assert (dist < 1e-12).sum() >= 2
    # Pickling keeps the added vertices and the pieces.
    again = pickle.loads(pickle.dumps(tri))
    assert np.array_equal(again.points, tri.points)
    assert np.array_equal(again.segments, tri.segments)
    assert np.array_equal(again.added_points, tri.added_points)


def test_split_crossing_z_is_interpolated_and_names_are_checked():
    pts = np.array([[0, 0, 0], [2, 2, 4], [0, 2, 2], [2, 0, 2], [3, 1, 0]], dtype=float)
    tri = tingrow.triangulate(pts, constraints=[[0, 1], [2, 3]], crossings="split")
    # The diagonals cross at (1, 1), z = 2 along both.
    assert tri.points.shape == (6, 3)
    assert tri.points[5].tolist() == [1.0, 1.0, 2.0]
    with pytest.raises(ValueError, match="crossings"):
        tingrow.triangulate(pts, constraints=[[0, 1]], crossings="snap")
    # Without crossings nothing changes: the input array itself, the segments as given.
    tri = tingrow.triangulate(pts, constraints=[[0, 1]], crossings="split")
    assert tri.points is pts
    assert tri.segments.tolist() == [[0, 1]]
    assert tri.added_points.shape == (0, 2)
