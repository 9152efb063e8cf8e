"""tingrow.check: the exact validator finds what is wrong with broken meshes."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_valid, uniform

import tingrow

SQUARE = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0], [1.0, 0.5]])


def good_mesh():
    tri = tingrow.triangulate(SQUARE)
    assert_valid(SQUARE, tri.triangles)
    return tri.triangles.copy()


def kinds(report):
    return {p.kind for p in report.problems}


def test_a_valid_mesh_passes_with_counts():
    points = uniform(2000, seed=60)
    tri = tingrow.triangulate(points)
    report = tingrow.check(points, tri.triangles)
    assert report.is_valid() and report.problem_count == 0 and report.problems == []
    assert report.triangles == len(tri.triangles)
    assert report.distinct_points == 2000 and report.hull_points == len(tri.hull)
    assert report.interior_edges == (3 * len(tri.triangles) - len(tri.hull)) // 2
    assert str(report).startswith("valid Delaunay triangulation")
    assert "valid=True" in repr(report)


def test_clockwise_triangle():
    t = good_mesh()
    t[1] = t[1, [0, 2, 1]]
    assert "clockwise" in kinds(tingrow.check(SQUARE, t))


def test_missing_triangle_leaves_a_hole():
    t = good_mesh()
    report = tingrow.check(SQUARE, t[1:])
    assert not report.is_valid()
    assert kinds(report) & {"not-hull-edge", "missing-hull-edge", "triangle-count"}


def test_missing_point():
    points = np.r_[SQUARE, [[1.0, 1.5]]]
    report = tingrow.check(points, good_mesh())
    assert "missing-point" in kinds(report)
    problem = next(p for p in report.problems if p.kind == "missing-point")
    assert problem.data == {"index": 5} and "point 5" in str(problem)


def test_non_delaunay_diagonal():
    # A quad whose short diagonal is the Delaunay one; use the long one instead.
    points = np.array([[0.0, 0.0], [4.0, -1.0], [8.0, 0.0], [4.0, 1.0]])
    delaunay = tingrow.triangulate(points).triangles
    assert_valid(points, delaunay)
    flipped = np.array([[0, 1, 2], [0, 2, 3]])
    report = tingrow.check(points, flipped)
    assert kinds(report) == {"not-delaunay"}
    assert set(report.problems[0].data) == {"triangle", "neighbour"}


def test_duplicate_locations_used_twice():
    points = np.r_[SQUARE, SQUARE[:1]]
    t = good_mesh()
    t[t == 0] = 5  # the copy of point 0 in some triangles, the original in none
    assert tingrow.check(points, t).is_valid(), "either copy may represent the location"
    t2 = good_mesh()
    first = np.flatnonzero((t2 == 0).any(axis=1))[0]
    t2[first][t2[first] == 0] = 5
    assert "shared-location" in kinds(tingrow.check(points, t2))


def test_index_beyond_the_points_is_reported():
    t = good_mesh()
    t[0, 0] = 99
    report = tingrow.check(SQUARE, t)
    assert kinds(report) == {"index-out-of-range"}


def test_non_finite_points_are_reported():
    points = SQUARE.copy()
    points[4, 0] = np.nan
    assert "non-finite-point" in kinds(tingrow.check(points, good_mesh()))


def test_many_problems_are_counted_beyond_the_listed_hundred():
    points = uniform(3000, seed=61)
    t = tingrow.triangulate(points).triangles.copy()
    t[:, [1, 2]] = t[:, [2, 1]]  # every triangle clockwise
    report = tingrow.check(points, t)
    assert report.problem_count >= len(t) and len(report.problems) == 100
    assert "and" in str(report) and "more" in str(report)


def test_empty_triangle_list():
    report = tingrow.check(SQUARE, [])
    assert not report.is_valid()
    assert tingrow.check(SQUARE, np.empty((0, 3), dtype=np.int64)).problem_count == report.problem_count


@pytest.mark.parametrize("dtype", [np.int8, np.uint16, np.int32, np.uint32, np.int64, np.uint64])
def test_index_dtypes(dtype):
    assert tingrow.check(SQUARE, good_mesh().astype(dtype)).is_valid()


def test_bad_arguments():
    with pytest.raises(ValueError, match=r"triangles\[0, 1\] = -1"):
        tingrow.check(SQUARE, [[0, -1, 2]])
    with pytest.raises(TypeError, match=r"triangles must be an array of shape \(m, 3\) of integers"):
        tingrow.check(SQUARE, [[0.0, 1.0, 2.0]])
    with pytest.raises(ValueError, match=r"\(m, 3\)"):
        tingrow.check(SQUARE, [[0, 1]])
    with pytest.raises(ValueError, match=r"\(n, 2\) or \(n, 3\)"):
        tingrow.check([1, 2, 3], [[0, 1, 2]])
