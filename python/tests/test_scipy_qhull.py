"""scipy's own tests of Delaunay, Voronoi and ConvexHull (``scipy/spatial/tests/test_qhull.py``
of the installed scipy), run against tingrow's classes; and, for each test excluded there, a
check that tingrow's answer is a correct one.

The file is run in a separate pytest process with ``scipy_qhull_plugin.py`` (which swaps the
classes, skips N-D input and marks the exclusions strict xfail); this test asserts that the
run passed, that every exclusion was seen (and failed: strict xfail) and that nothing else was
skipped or failed.
"""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import xml.etree.ElementTree as ET
from fractions import Fraction

import numpy as np
import pytest
import scipy.spatial
import scipy_qhull_plugin as plugin
from conftest import assert_valid, reference, triangle_set

import tingrow

HERE = pathlib.Path(__file__).resolve().parent
SCIPY_TESTS = pathlib.Path(scipy.spatial.__file__).parent / "tests" / "test_qhull.py"


def run_scipy_tests(tmp_path):
    ini = tmp_path / "pytest.ini"
    ini.write_text("[pytest]\nfilterwarnings = error\n", encoding="utf-8")
    junit = tmp_path / "junit.xml"
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(HERE), env.get("PYTHONPATH", "")])
    command = [
        sys.executable, "-m", "pytest", "-p", "scipy_qhull_plugin", "-c", str(ini),
        "--rootdir", str(tmp_path), "--confcutdir", str(SCIPY_TESTS.parent),
        "-p", "no:cacheprovider", "-q", "-rfE", f"--junitxml={junit}", str(SCIPY_TESTS),
    ]  # fmt: skip
    done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=1800)
    return done, ET.parse(junit).getroot()


def test_scipys_own_test_file_passes(tmp_path):
    assert SCIPY_TESTS.is_file(), f"scipy's test file is not installed at {SCIPY_TESTS}"
    done, root = run_scipy_tests(tmp_path)
    tail = done.stdout[-6000:] + done.stderr[-3000:]
    print(tail)
    assert done.returncode == 0, tail
    outcome = {}
    for case in root.iter("testcase"):
        cls = case.get("classname", "").rsplit(".", 1)[-1]
        key = (cls + "::" if cls.startswith("Test") else "") + case.get("name")
        skipped = case.find("skipped")
        if case.find("failure") is not None or case.find("error") is not None:
            outcome[key] = "failed"
        elif skipped is not None:
            outcome[key] = "xfail" if skipped.get("type") == "pytest.xfail" else "skip: " + skipped.get("message", "")
        else:
            outcome[key] = "passed"
    assert not [k for k, v in outcome.items() if v == "failed"]
    # Every exclusion this scipy version has was run and failed (strict xfail), nothing else.
    assert {k for k, v in outcome.items() if v == "xfail"} == set(plugin.EXCLUDED) & set(outcome)
    passed = [k for k, v in outcome.items() if v == "passed"]
    assert len(passed) >= 75, passed
    for key, value in outcome.items():
        if value.startswith("skip"):
            assert (
                "N-D" in value or "HalfspaceIntersection" in value or key in plugin.SKIPPED
            ), (key, value)
    # The 2-D tests of every replaced class ran.
    for prefix in ("TestDelaunay::", "TestVoronoi::", "TestConvexHull::", "TestUtilities::"):
        assert any(k.startswith(prefix) for k in passed), prefix


# --- each exclusion: tingrow's answer is a correct one ---------------------------------------


def incircle(a, b, c, d):
    a, b, c, d = ([Fraction(float(v)) for v in p] for p in (a, b, c, d))
    m = [(p[0] - d[0], p[1] - d[1]) for p in (a, b, c)]
    m = [(x, y, x * x + y * y) for x, y in m]
    det = (
        m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2])
        - m[0][1] * (m[1][0] * m[2][2] - m[2][0] * m[1][2])
        + m[0][2] * (m[1][0] * m[2][1] - m[2][0] * m[1][1])
    )
    return (det > 0) - (det < 0)


def orient(a, b, c):
    a, b, c = ([Fraction(float(v)) for v in p] for p in (a, b, c))
    det = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (det > 0) - (det < 0)


SQUARE = np.array([(0, 0), (0, 1), (1, 1), (1, 0)], dtype=np.float64)


def test_square_find_simplex_convex_hull_and_2d_square():
    """test_find_simplex, test_convex_hull, test_2d_square: the square's four corners are
    cocircular, so both diagonals are Delaunay; Qhull picks 1-3, tingrow's perturbation 0-2.
    Both are valid, and everything the tests derive from them holds for tingrow's."""
    ours = tingrow.Delaunay(SQUARE)
    qhull = reference("Delaunay", SQUARE)
    assert_valid(SQUARE, ours.simplices)
    assert_valid(SQUARE, qhull.simplices)  # Qhull's is Delaunay too: the tie is a choice
    assert incircle(*SQUARE[[0, 3, 2, 1]]) == 0
    for p in [(0.25, 0.25), (0.75, 0.75), (0.3, 0.2)]:
        i = ours.find_simplex(p)
        assert i >= 0 and scipy.spatial.tsearch(ours, p) == i
        b = ours.transform[i, :2] @ (np.asarray(p) - ours.transform[i, 2])
        assert (np.r_[b, 1 - b.sum()] >= 0).all(), "the point is in the simplex found"
    assert {frozenset(e) for e in ours.convex_hull.tolist()} == {frozenset(e) for e in qhull.convex_hull.tolist()}
    assert (ours.neighbors == -1).sum() == 4 and sorted(ours.neighbors.max(axis=1).tolist()) == [0, 1]


def test_joggle_is_refused_and_not_needed():
    """test_joggle and test_incremental[some-points-chunk-*]: QJ raises ValueError; without it
    tingrow already uses every distinct point (what joggle is for) and incremental mode gives
    the triangulation of all points."""
    rng = np.random.default_rng(1234)
    points = rng.random((10, 2))
    doubled = np.r_[points, points]
    for cls in ("Delaunay", "Voronoi"):
        with pytest.raises(ValueError, match="QJ.*joggle"):
            getattr(tingrow, cls)(doubled, qhull_options="QJ Qbb Pp")
    tri = tingrow.Delaunay(doubled)
    assert_valid(doubled, tri.simplices)
    assert set(tri.simplices.ravel().tolist()) == set(range(10)) and len(tri.coplanar) == 10
    some = np.asarray([(0, 0), (0, 1), (1, 0), (1, 1), (0.5, 0.5), (0.5, 1.5)], dtype=float)
    for chunk in (1, 4, 16):
        for cls in ("Delaunay", "Voronoi"):
            obj = getattr(tingrow, cls)(some[:4], incremental=True, qhull_options="Pp")
            for j in range(4, len(some), chunk):
                obj.add_points(some[j : j + chunk])
            whole = getattr(tingrow, cls)(some)
            if cls == "Delaunay":
                assert triangle_set(obj.simplices) == triangle_set(whole.simplices)
                assert_valid(some, obj.simplices)
            else:
                np.testing.assert_array_equal(obj.vertices, whole.vertices)
                assert obj.ridge_vertices == whole.ridge_vertices


def test_voronoi_simple_grid_is_qvoronois_up_to_order():
    """test_simple: the 3 x 3 grid's diagram is qvoronoi's (same vertices, regions and ridges);
    only the order differs (Qhull's regions are partly clockwise, partly counter-clockwise)."""
    grid = np.array([(x, y) for x in range(3) for y in range(3)], dtype=float)
    ours = tingrow.Voronoi(grid)
    ref = reference("Voronoi", grid)
    key = lambda vor, i: (np.inf, np.inf) if i < 0 else tuple(vor.vertices[i].tolist())  # noqa: E731
    assert sorted(map(tuple, ours.vertices.tolist())) == sorted(map(tuple, ref.vertices.tolist()))
    for p in range(len(grid)):
        r1 = ours.regions[ours.point_region[p]]
        r2 = ref.regions[ref.point_region[p]]
        assert sorted(key(ours, i) for i in r1) == sorted(key(ref, i) for i in r2)
        bounded = [ours.vertices[i] for i in r1 if i >= 0]
        if -1 not in r1:  # tingrow lists each region counter-clockwise around its point
            ang = [np.arctan2(*(v - grid[p])[::-1]) for v in bounded]
            assert sum(np.diff(np.unwrap(ang + ang[:1])) > 0) == len(ang)
    ridges = lambda vor: {frozenset(p): sorted(key(vor, i) for i in rv) for p, rv in zip(vor.ridge_points.tolist(), vor.ridge_vertices)}  # noqa: E731
    assert ridges(ours) == ridges(ref)


def _ccw(points, simplices):
    a, b, c = (points[simplices[:, k]] for k in range(3))
    o = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    out = simplices.copy()
    out[o < 0] = out[o < 0][:, [0, 2, 1]]
    return out


def test_degenerate_barycentric_transforms_hold():
    """test_degenerate_barycentric_transforms: the test's properties hold (every non-degenerate
    triangle's centroid is found in it; NaN transforms only for near-zero-area triangles); only
    the count of such slivers differs from the test's bound (< 23, Qhull's count): the exact
    triangulation of this set (nearly collinear runs) has 31, every one positively oriented and
    the whole valid, while Qhull's has 22 but is no triangulation (zero-area triangles, edges
    that fail the empty-circle test)."""
    data = np.load(SCIPY_TESTS.parent / "data" / "degenerate_pointset.npz")
    points = data["c"]
    data.close()
    tri = tingrow.Delaunay(points)
    assert_valid(points, tri.simplices)
    assert tri.triangulation.stats.vertices == len(np.unique(points, axis=0)), "no point dropped"
    qhull = reference("Delaunay", points)
    assert not tingrow.check(points, _ccw(points, qhull.simplices)).is_valid()
    bad = np.isnan(tri.transform[:, 0, 0])
    assert bad.sum() >= 23 > np.isnan(qhull.transform[:, 0, 0]).sum()
    # No correct answer can pass the test's bound: a triangle with no exactly cocircular
    # neighbour is a face of the unique Delaunay subdivision, so it is in *every* Delaunay
    # triangulation of the set; at least 23 of the slivers are such triangles.
    core = tri.triangulation
    dual = tingrow._core._voronoi(np.asarray(points, float), core.triangles, core.halfedges)
    group = dual["triangle_vertex"]
    alone = np.bincount(group)[group] == 1
    assert np.array_equal(np.sort(np.asarray(core.triangles).reshape(-1, 3), 1), np.sort(tri.simplices, 1))
    assert (bad & alone).sum() >= 23
    vertices = tri.points[tri.simplices]
    centroids = vertices.mean(axis=1)
    T = tri.transform
    c = np.einsum("ijk,ik->ij", T[:, :2, :], centroids - T[:, 2, :])
    with np.errstate(invalid="ignore"):
        ok = np.isnan(c).all(axis=1) | (abs(c - 1 / 3) / (1 / 3) < 0.1).all(axis=1)
    assert ok.all()
    q = vertices[:, :-1, :] - vertices[:, -1, None, :]
    volume = np.linalg.det(q)
    assert (np.isfinite(T[:, 0, 0]) | (np.abs(volume) < np.sqrt(np.finfo(float).eps))).all()
    assert ((tri.find_simplex(centroids) != -1) | np.isnan(T[:, 0, 0])).all()


def test_more_barycentric_transforms_2d_part():
    """The 2-D part of test_more_barycentric_transforms (skipped there as it loops to 5-D)."""
    eps = np.finfo(float).eps
    x = np.linspace(0, 1, 70)
    grid = np.c_[list(map(np.ravel, np.broadcast_arrays(*np.ix_(x, x))))].T
    np.random.seed(1234)
    m = np.random.rand(grid.shape[0]) < 0.2
    jittered = grid.copy()
    jittered[m, :] += 2 * eps * (np.random.rand(*jittered[m, :].shape) - 0.5)
    for points, tol in ((grid, 0), (jittered, 2 * eps), (np.r_[jittered, jittered], 2 * eps)):
        tri = tingrow.Delaunay(points)
        assert_valid(points, tri.simplices)
        centroids = tri.points[tri.simplices].mean(axis=1)
        T = tri.transform
        c = np.einsum("ijk,ik->ij", T[:, :2, :], centroids - T[:, 2, :])
        with np.errstate(invalid="ignore"):
            assert (np.isnan(c).all(axis=1) | (abs(c - 1 / 3) * 3 < 0.1).all(axis=1)).all()
        j = tri.find_simplex(centroids)
        at_boundary = (centroids <= tol).any(axis=1) | (centroids >= 1 - tol).any(axis=1)
        assert ((j != -1) | at_boundary).all()


def test_furthest_site_layout_follows_qhulls_facets():
    """TestDelaunay/TestVoronoi::test_furthest_site pass in scipy's file; here the conventions
    that make them pass are checked on random input against their definitions: every
    furthest-site row clockwise and from its largest index down except for the swap of its
    first two, the rows sorted by their vertices in decreasing order, every point in every row's circumcircle (exactly); every unbounded region -1
    first, then its chain from the end with the larger vertex index, and every bounded one
    counter-clockwise."""
    rng = np.random.default_rng(7)
    for trial in range(40):
        points = rng.random((int(rng.integers(5, 60)), 2))
        if trial % 4 == 0:
            points = np.round(points * 8) / 8  # ties: cocircular hull corners
            points = np.unique(points, axis=0)
        ours = tingrow.Delaunay(points, furthest_site=True)
        keys = [sorted(t, reverse=True) for t in ours.simplices.tolist()]
        assert keys == sorted(keys), "rows sorted by their vertices in decreasing order"
        for a, b, c in ours.simplices.tolist():
            assert orient(points[a], points[b], points[c]) < 0, "clockwise"
            assert a > c and b > c and (a > b or (b > a and orient(*points[[b, a, c]]) > 0))
            assert all(incircle(points[a], points[c], points[b], points[q]) >= 0 for q in range(len(points)))
        for furthest in (False, True):
            vor = tingrow.Voronoi(points, furthest_site=furthest)
            for p_, r in enumerate(vor.point_region.tolist()):
                region = vor.regions[r]
                if -1 in region:
                    assert region[0] == -1 and region.count(-1) == 1
                    assert len(region) < 3 or region[1] > region[-1]
                elif len(region) >= 3 and not furthest:
                    v = vor.vertices[region] - points[p_]
                    area2 = np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
                    assert area2 > 0, "a bounded region is counter-clockwise"


GOOD_SQUARE = np.array([[0.2, 0.2], [0.2, 0.4], [0.4, 0.4], [0.4, 0.2], [0.3, 0.6]])


@pytest.mark.parametrize("visibility", ["QG4", "QG-4"])
@pytest.mark.parametrize(
    "new", [None, [[0.3, 0.7]], [[0.3, -0.7]], [[0.3, 0.41]], [[0.5, 0.6], [0.6, 0.6]], [[0.3, 0.6 + 1e-16]]]
)
def test_good_marks_the_same_edges_as_qhull(visibility, new):
    """test_good2d and test_good2d_incremental_changes: ``good`` marks exactly the
    edges Qhull marks (as a map edge -> good); only the edges' order differs."""
    ours = tingrow.ConvexHull(GOOD_SQUARE, incremental=new is not None, qhull_options=visibility)
    ref = reference("ConvexHull", GOOD_SQUARE, incremental=new is not None, qhull_options=visibility)
    if new is not None:
        ours.add_points(new)
        ref.add_points(new)
    as_map = lambda h: {frozenset(e): bool(g) for e, g in zip(h.simplices.tolist(), h.good.tolist())}  # noqa: E731
    assert as_map(ours) == as_map(ref)
    assert 4 not in ours.vertices, "point n is left out of the hull, as in Qhull"


PATHOLOGICAL_2 = np.array(
    [[-1, -1], [-1, 0], [-1, 1], [0, -1], [0, 0], [0, 1], [1, -1 - np.finfo(np.float64).eps], [1, 0], [1, 1]]
)


def test_pathological_2_has_the_exact_diagram():
    """TestVoronoi::test_ridges[pathological-2] and test_incremental[pathological-2-*]: point 6
    is one ulp below the grid, so nothing here is cocircular and the exact diagram has two
    vertices 1e-16 apart (the two circumcentres of the split square 3-4-6-7) and one at
    y = -4.5e15 (the circumcentre of the sliver 0-3-6, a Delaunay triangle: (0, -1) is strictly
    inside the hull). Qhull merges both away. At the far vertex the sites' distances differ by
    less than their rounding, so the test's KDTree check cannot separate them; the test's
    vertex matching by np.allclose merges the two close vertices. The diagram is checked here
    exactly instead, and incremental mode gives exactly the same arrays."""
    points = PATHOLOGICAL_2
    vor = tingrow.Voronoi(points)
    assert_valid(points, vor.triangulation.triangles)
    tv = tingrow._core._voronoi(points, vor.triangulation.triangles, vor.triangulation.halfedges)[
        "triangle_vertex"
    ]
    tris = vor.triangulation.triangles.tolist()
    assert {frozenset(t) for t in tris} >= {frozenset((0, 3, 6))}
    assert vor.vertices[:, 1].min() < -1e15, "the sliver's circumcentre"
    for k, t in enumerate(tris):
        v = vor.vertices[tv[k]]
        d = [np.hypot(*(points[i] - v)) for i in t]
        assert max(d) - min(d) <= 2 * vor.vertex_error[tv[k]] + 4 * np.finfo(float).eps * max(d)
    # The square 3-4-7-6 is split into two triangles with two distinct, very close vertices
    # (one ulp: not cocircular); the exactly square cells of the upper rows merge.
    split = [k for k, t in enumerate(tris) if set(t) <= {3, 4, 6, 7}]
    assert len(split) == 2 and tv[split[0]] != tv[split[1]]
    a, b = vor.vertices[tv[split]]
    assert 0 < np.hypot(*(a - b)) < 1e-15
    # The ridges are the edges whose two triangles are not exactly cocircular (exact check).
    he = vor.triangulation.halfedges
    flat = vor.triangulation.triangles.ravel()
    cocircular = 0
    for e in np.flatnonzero(he > np.arange(he.size)).tolist():
        t = tris[e // 3]
        f = he[e]
        d = flat[f - f % 3 + (f % 3 + 2) % 3]
        cocircular += incircle(*points[t], points[d]) == 0
    assert len(vor.ridge_points) == (he >= 0).sum() // 2 + (he < 0).sum() - cocircular
    assert cocircular > 0
    for chunk in (1, 4, 16):
        obj = tingrow.Voronoi(points[:4], incremental=True)
        for j in range(4, len(points), chunk):
            obj.add_points(points[j : j + chunk])
        whole = tingrow.Voronoi(points, qhull_options="Qbb Qc")
        np.testing.assert_array_equal(obj.vertices, whole.vertices)
        assert obj.regions == whole.regions and obj.ridge_vertices == whole.ridge_vertices
