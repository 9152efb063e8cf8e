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
