"""tingrow.Voronoi, tingrow.ConvexHull, incremental mode and furthest_site, checked against the
exact triangulation (the validator, and exact rational arithmetic here) and against scipy's
own objects where the answer is unique."""

from __future__ import annotations

import pickle
from fractions import Fraction

import numpy as np
import pytest
import scipy.spatial
from conftest import assert_valid, reference, triangle_set, uniform

import tingrow


def incircle(a, b, c, d):
    """Exact sign of the incircle determinant (positive: d inside the circle of CCW a, b, c)."""
    a, b, c, d = ([Fraction(float(v)) for v in p] for p in (a, b, c, d))
    rows = [(p[0] - d[0], p[1] - d[1]) for p in (a, b, c)]
    m = [(x, y, x * x + y * y) for x, y in rows]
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


def circle(n, radius=1.0):
    angle = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.c_[np.cos(angle), np.sin(angle)] * radius


def lattice_circle(r):
    """Every integer point on the circle x² + y² = r²: exactly cocircular."""
    import math

    pts = set()
    for x in range(-r, r + 1):
        y = math.isqrt(r * r - x * x)
        if x * x + y * y == r * r:
            pts |= {(x, y), (x, -y)}
    return np.array(sorted(pts), dtype=float)


def grid(k):
    return np.array([(x, y) for x in range(k) for y in range(k)], dtype=float)


VORONOI_INPUTS = {
    "uniform-2000": uniform(2000, seed=60),
    "grid-20x20": grid(20),
    "rotated-grid": grid(15) @ np.array([[3.0, 4.0], [-4.0, 3.0]]),  # exact: integer rotation
    "circle-64": circle(64),
    "lattice-circle-1105": lattice_circle(1105),
    "square-corners-and-centre": np.array([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1]], dtype=float),
    "offset-2000": uniform(2000, seed=61) * 100 + [85_000.0, 447_000.0],
    "duplicates": np.r_[uniform(500, seed=62), uniform(500, seed=62)[:50]],
}


def check_voronoi(points, vor):
    """The properties of the exact Voronoi diagram, decided exactly where they are decisions."""
    tri = vor.triangulation
    assert_valid(points, tri.triangles)
    assert isinstance(vor, scipy.spatial.Voronoi) and vor.furthest_site is False
    assert vor.ridge_points.dtype == np.intc and vor.point_region.dtype == np.intp
    v = vor.vertices
    err = vor.vertex_error
    assert np.isfinite(err).all() and (err >= 0).all()
    # 1. Every Voronoi vertex is equidistant from the sites of its triangles, to the stated
    # accuracy: |d(v, p) - d(v, q)| <= 2 * err (+ the rounding of the two distances).
    group = np.empty(len(tri.triangles), dtype=np.intp)
    tv = tingrow._core._voronoi(points, tri.triangles, tri.halfedges)["triangle_vertex"]
    group[:] = tv
    centre = v[group]
    dist = np.linalg.norm(points[tri.triangles] - centre[:, None, :], axis=2)
    spread = dist.max(axis=1) - dist.min(axis=1)
    rounding = 4 * np.finfo(float).eps * dist.max(axis=1)
    assert (spread <= 2 * err[group] + rounding).all()
    # 2. The ridges are the dual of the merged triangulation: an interior edge is a ridge
    # exactly when its two triangles are not exactly cocircular; every hull edge is an
    # infinite ridge.
    he = tri.halfedges
    t = tri.triangles.ravel()
    e = np.arange(he.size)
    nxt = np.where(e % 3 == 2, e - 2, e + 1)
    ridges = {frozenset(r) for r in vor.ridge_points.tolist()}
    assert len(ridges) == len(vor.ridge_points), "one ridge per pair of sites"
    interior = np.flatnonzero(he > e)
    rng = np.random.default_rng(63)
    sample = interior if interior.size <= 3000 else rng.choice(interior, 3000, replace=False)
    for i in sample.tolist():
        k = i // 3
        a, b, c = tri.triangles[k]
        d = t[he[i] - he[i] % 3 + (he[i] % 3 + 2) % 3]
        cocircular = incircle(points[a], points[b], points[c], points[d]) == 0
        assert (frozenset((int(t[i]), int(t[nxt[i]]))) in ridges) == (not cocircular)
        assert (group[k] == group[he[i] // 3]) == cocircular
    hull_edges = {frozenset((int(t[i]), int(t[nxt[i]]))) for i in np.flatnonzero(he < 0)}
    infinite = {frozenset(p) for p, rv in zip(vor.ridge_points.tolist(), vor.ridge_vertices) if -1 in rv}
    assert infinite == hull_edges
    # 3. Regions: the vertices of the triangles around each site, unbounded on the hull.
    on_hull = set(tri.hull.tolist())
    for p in rng.choice(len(points), min(300, len(points)), replace=False).tolist():
        region = vor.regions[vor.point_region[p]]
        rep = tri.vertex_of[p]
        around = set(group[np.flatnonzero((tri.triangles == rep).any(axis=1))].tolist())
        assert set(region) - {-1} == around
        assert (-1 in region) == (rep in on_hull)
        assert len(region) == len(set(region)), "each vertex once"
    # The empty region of Qhull's point at infinity (option Qz) comes first; no point has it.
    assert vor.regions[0] == [] and 0 not in vor.point_region
    assert len(vor.regions) == 1 + tri.stats.vertices


@pytest.mark.parametrize("name", list(VORONOI_INPUTS))
def test_voronoi_is_the_exact_dual(name):
    points = VORONOI_INPUTS[name]
    check_voronoi(points, tingrow.Voronoi(points))


@pytest.mark.parametrize("name", list(VORONOI_INPUTS))
def test_both_dual_paths_agree(name):
    """Voronoi takes the dual of the engine's own mesh (working order); ``_core._voronoi``
    takes it from given triangles (renumbered by first use). The same diagram, array for array
    (the regions' order is free, so they are compared point by point)."""
    points = VORONOI_INPUTS[name]
    vor = tingrow.Voronoi(points)
    tri = vor.triangulation
    given = tingrow._core._voronoi(points, tri.triangles, tri.halfedges)
    np.testing.assert_array_equal(vor.vertices, given["vertices"])
    np.testing.assert_array_equal(vor.vertex_error, given["vertex_error"])
    np.testing.assert_array_equal(vor.ridge_points, given["ridge_points"])
    np.testing.assert_array_equal(vor._ridge_array, given["ridge_vertices"])
    region = lambda d, p: d["region"][d["region_start"][p] : d["region_end"][p]].tolist()  # noqa: E731
    ours = {"region": vor._region_csr[2], "region_start": vor._region_csr[0], "region_end": vor._region_csr[1]}
    for p in range(len(points)):
        assert region(ours, p) == region(given, p), p
    assert sorted(given["region_order"].tolist()) == list(range(len(points)))


def test_cocircular_sets_give_the_true_diagram():
    # 20 x 20 grid: (19 x 19) unit squares, each one Voronoi vertex at its centre.
    points = grid(20)
    vor = tingrow.Voronoi(points)
    assert len(vor.vertices) == 19 * 19
    assert {tuple(v) for v in vor.vertices.tolist()} == {(x + 0.5, y + 0.5) for x in range(19) for y in range(19)}
    # No ridge across a diagonal: only axis neighbours are Voronoi neighbours.
    d = np.abs(points[vor.ridge_points[:, 0]] - points[vor.ridge_points[:, 1]]).sum(axis=1)
    assert (d == 1).all() and len(d) == 2 * 20 * 19
    # Points exactly on a circle: one vertex (the centre), every ridge infinite at one end.
    points = lattice_circle(1105)
    vor = tingrow.Voronoi(points)
    assert len(points) > 100 and len(vor.vertices) == 1
    assert np.hypot(*vor.vertices[0]) <= vor.vertex_error[0] < 1e-9
    assert all(sorted(rv) == [-1, 0] for rv in vor.ridge_vertices) and len(vor.ridge_vertices) == len(points)
    # Rounded cos/sin points are not exactly cocircular: the diagram has many vertices, all
    # within rounding of the centre.
    vor = tingrow.Voronoi(circle(64))
    assert len(vor.vertices) > 1 and np.abs(vor.vertices).max() < 1e-12


@pytest.mark.parametrize("name", ["uniform-2000", "offset-2000"])
def test_voronoi_matches_scipy_where_the_answer_is_unique(name):
    points = VORONOI_INPUTS[name]
    ours = tingrow.Voronoi(points)
    ref = reference("Voronoi", points)
    if name.startswith("offset"):
        # Qhull's triangulation of this set is not Delaunay (test_scipy.py); nothing to compare
        # but the count of ridges, which its broken edges change.
        check_voronoi(points, ours)
        return
    assert len(ours.vertices) == len(ref.vertices)
    # Match vertices by their triangles' sites: ridge (p, q) -> its two vertex positions.
    def ridge_geometry(vor):
        out = {}
        for p, rv in zip(vor.ridge_points.tolist(), vor.ridge_vertices):
            ends = sorted(tuple(np.round(vor.vertices[i], 9)) if i >= 0 else (np.inf, np.inf) for i in rv)
            out[frozenset(p)] = ends
        return out

    g_ours, g_ref = ridge_geometry(ours), ridge_geometry(ref)
    assert g_ours.keys() == g_ref.keys()
    for key in g_ours:
        np.testing.assert_allclose(g_ours[key], g_ref[key], rtol=1e-9, atol=1e-9)
    for p in range(0, len(points), 7):
        r1 = sorted(tuple(np.round(ours.vertices[i], 9)) if i >= 0 else (np.inf,) * 2 for i in ours.regions[ours.point_region[p]])
        r2 = sorted(tuple(np.round(ref.vertices[i], 9)) if i >= 0 else (np.inf,) * 2 for i in ref.regions[ref.point_region[p]])
        np.testing.assert_allclose(r1, r2, rtol=1e-9, atol=1e-9)


def test_voronoi_plot_2d_draws_ours(tmp_path):
    import matplotlib.pyplot as plt

    points = uniform(200, seed=64)
    vor = tingrow.Voronoi(points)
    fig = scipy.spatial.voronoi_plot_2d(vor)
    fig.savefig(tmp_path / "v.png")
    plt.close(fig)
    check_voronoi(points, vor)


def test_voronoi_vertices_are_accurate_far_from_the_origin():
    points = uniform(3000, seed=65) * 50 + [85_000.0, 447_000.0]
    vor = tingrow.Voronoi(points)
    check_voronoi(points, vor)
    # The bound is relative to the triangles' size, not to the coordinates' magnitude.
    assert np.median(vor.vertex_error) < 1e-9


def test_voronoi_scales_like_the_triangulation():
    for factor in (1e-300, 1e300):
        points = uniform(500, seed=66) * factor
        vor = tingrow.Voronoi(points)
        unit = tingrow.Voronoi(points / factor)
        assert vor.ridge_points.tolist() == unit.ridge_points.tolist()
        np.testing.assert_allclose(vor.vertices / factor, unit.vertices, rtol=1e-9, atol=1e-9)


# --- ConvexHull -----------------------------------------------------------------------------

HULL_INPUTS = {
    "uniform-5000": uniform(5000, seed=70),
    "gaussian-5000": np.random.default_rng(71).normal(size=(5000, 2)),
    "circle-1000": circle(1000),
    "grid-30x30": grid(30),
    "offset-3000": uniform(3000, seed=72) * 10 + [85_000.0, 447_000.0],
    "duplicates": np.r_[uniform(300, seed=73), uniform(300, seed=73)],
    "tiny-1e-300": uniform(1000, seed=74) * 1e-300,
}


def check_hull(points, hull):
    tri = tingrow.triangulate(points)
    assert_valid(points, tri.triangles)
    # The corners of the validated triangulation's hull, by exact orientation.
    hp = tri.hull
    h = len(hp)
    corners = [
        int(hp[i]) for i in range(h) if orient(points[hp[i - 1]], points[hp[i]], points[hp[(i + 1) % h]]) > 0
    ]
    assert isinstance(hull, scipy.spatial.ConvexHull)
    v = hull.vertices.tolist()
    assert v == corners[corners.index(v[0]) :] + corners[: corners.index(v[0])], "CCW, corners only"
    s = hull.simplices
    assert s.dtype == np.intc and s.shape == (len(v), 2)
    assert {tuple(e) for e in s.tolist()} == {(v[i], v[(i + 1) % len(v)]) for i in range(len(v))}
    for i, (a, b) in enumerate(s.tolist()):
        assert b in s[hull.neighbors[i, 0]].tolist() and a in s[hull.neighbors[i, 1]].tolist()
    eq = hull.equations
    np.testing.assert_allclose(np.linalg.norm(eq[:, :2], axis=1), 1.0)
    scale = np.abs(points).max()
    dist = points @ eq[:, :2].T + eq[:, 2]
    assert (dist <= 1e-12 * scale).all(), "every point inside every edge's half-plane"
    np.testing.assert_allclose(hull.volume, np.abs(_shoelace(points[hull.vertices])), rtol=1e-12)
    assert hull.good is None and hull.coplanar.shape == (0, 3)


def _shoelace(poly):
    x, y = poly[:, 0] - poly[0, 0], poly[:, 1] - poly[0, 1]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


@pytest.mark.parametrize("name", list(HULL_INPUTS))
def test_convex_hull_against_the_validated_triangulation(name):
    points = HULL_INPUTS[name]
    check_hull(points, tingrow.ConvexHull(points))


@pytest.mark.parametrize("name", ["uniform-5000", "gaussian-5000", "circle-1000", "grid-30x30"])
def test_convex_hull_matches_scipy(name):
    points = HULL_INPUTS[name]
    ours = tingrow.ConvexHull(points)
    ref = reference("ConvexHull", points)
    assert set(ours.vertices.tolist()) == set(ref.vertices.tolist())
    assert {frozenset(e) for e in ours.simplices.tolist()} == {frozenset(e) for e in ref.simplices.tolist()}
    np.testing.assert_allclose(ours.area, ref.area, rtol=1e-12)
    np.testing.assert_allclose(ours.volume, ref.volume, rtol=1e-12)
    order = {frozenset(e): i for i, e in enumerate(ref.simplices.tolist())}
    idx = [order[frozenset(e)] for e in ours.simplices.tolist()]
    np.testing.assert_allclose(ours.equations, ref.equations[idx], atol=1e-12)


def test_collinear_boundary_points_are_coplanar_with_qc_as_in_scipy():
    points = np.r_[grid(5), grid(5)[:3]]  # boundary points, collinear runs and duplicates
    ours = tingrow.ConvexHull(points, qhull_options="Qc")
    ref = reference("ConvexHull", points, qhull_options="Qc")
    check_hull(points, tingrow.ConvexHull(points))
    assert sorted(ours.vertices.tolist()) == sorted(ref.vertices.tolist()) == [0, 4, 20, 24]
    assert sorted(ours.coplanar[:, 0].tolist()) == sorted(ref.coplanar[:, 0].tolist())
    for point, edge, vertex in ours.coplanar.tolist():
        a, b = ours.simplices[edge]
        assert orient(points[a], points[b], points[point]) == 0
        assert vertex in (a, b)
        da, db = (np.hypot(*(points[point] - points[q])) for q in (a, b))
        assert np.hypot(*(points[point] - points[vertex])) == min(da, db)


def test_good_marks_the_edges_a_point_sees():
    rng = np.random.default_rng(75)
    for _ in range(20):
        points = rng.random((30, 2))
        for option in ("QG3", "QG-3"):
            ours = tingrow.ConvexHull(points, qhull_options=option)
            ref = reference("ConvexHull", points, qhull_options=option)
            good_ours = {frozenset(e): g for e, g in zip(ours.simplices.tolist(), ours.good.tolist())}
            good_ref = {frozenset(e): g for e, g in zip(ref.simplices.tolist(), ref.good.tolist())}
            assert good_ours == good_ref
            assert 3 not in ours.vertices


def test_convex_hull_errors():
    with pytest.raises(tingrow.AllCollinearError):
        tingrow.ConvexHull([[0, 0], [1, 1], [2, 2], [3, 3]])
    with pytest.raises(tingrow.TooFewPointsError):
        tingrow.ConvexHull([[0, 0], [1, 1], [0, 0]])
    with pytest.raises(tingrow.NonFiniteError) as e:
        tingrow.ConvexHull([[0, 0], [1, 1], [2, np.nan]])
    assert e.value.index == 2
    with pytest.raises(ValueError, match="QG7: there is no point 7"):
        tingrow.ConvexHull(uniform(5), qhull_options="QG7")


# --- incremental mode -----------------------------------------------------------------------


@pytest.mark.parametrize("cls", ["Delaunay", "Voronoi", "ConvexHull"])
def test_incremental_equals_all_at_once(cls):
    points = uniform(3000, seed=80)
    make = getattr(tingrow, cls)
    obj = make(points[:10], incremental=True)
    restart = make(points[:10], incremental=True)
    for chunk in np.array_split(points[10:], 7):
        obj.add_points(chunk)
    restart.add_points(points[10:], restart=True)
    whole = make(points)
    for o in (obj, restart):
        assert o.npoints == len(points)
        np.testing.assert_array_equal(o.points, points)
        if cls == "Delaunay":
            assert triangle_set(o.simplices) == triangle_set(whole.simplices)
            assert_valid(points, o.simplices)
            assert o.transform.shape == (o.nsimplex, 3, 2), "caches are reset"
        elif cls == "Voronoi":
            np.testing.assert_array_equal(o.vertices, whole.vertices)
            assert o.regions == [r for r in whole.regions if r] or o.regions == whole.regions[1:]
            check_voronoi_incremental(points, o)
        else:
            assert set(o.vertices.tolist()) == set(whole.vertices.tolist())
            check_hull(points, make(points))
    obj.close()
    with pytest.raises(RuntimeError, match="incremental mode not enabled or already closed"):
        obj.add_points(points[:3])


def check_voronoi_incremental(points, vor):
    # Incremental mode has no Qz point at infinity (as in scipy): one region per point.
    assert len(vor.regions) == len(points) and [] not in vor.regions
    assert_valid(points, vor.triangulation.triangles)


def test_incremental_hull_keeps_the_surviving_edges_in_place():
    points = np.array([[0.2, 0.2], [0.2, 0.4], [0.4, 0.4], [0.4, 0.2]])
    hull = tingrow.ConvexHull(points, incremental=True)
    before = hull.simplices.tolist()
    hull.add_points([[0.3, -0.5]])  # replaces the bottom edge by two
    after = hull.simplices.tolist()
    survivors = [e for e in before if e in after]
    assert after[: len(survivors)] == survivors and len(after) == 5
    check_hull(hull.points, hull)


@pytest.mark.parametrize("name", ["uniform-200", "circle-60", "square-grid"])
def test_incremental_hull_adds_points_one_at_a_time(name):
    """A batch of add_points orders the hull edges as adding its points one call each would
    (Qhull adds them one at a time): survivors first, in their order, then each new edge
    in the order its later end arrived. Checked against the one-point-at-a-time run itself."""
    points = {"uniform-200": uniform(200, seed=81), "circle-60": circle(60), "square-grid": grid(8)}[name]
    rng = np.random.default_rng(82)
    points = points[rng.permutation(len(points))]
    start = next(k for k in range(3, len(points)) if abs(orient(*points[k - 3 : k])) > 0)
    batch = tingrow.ConvexHull(points[:start], incremental=True)
    single = tingrow.ConvexHull(points[:start], incremental=True)
    batch.add_points(points[start:])
    for p in points[start:]:
        single.add_points([p])
    assert batch.simplices.tolist() == single.simplices.tolist()
    np.testing.assert_array_equal(batch.neighbors, single.neighbors)
    check_hull(points, batch)


# --- furthest_site --------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["uniform-500", "circle-40", "gaussian-300", "square-grid"])
def test_furthest_site_delaunay(name):
    points = {
        "uniform-500": uniform(500, seed=90),
        "circle-40": circle(40),
        "gaussian-300": np.random.default_rng(91).normal(size=(300, 2)),
        "square-grid": grid(6),
    }[name]
    tri = tingrow.Delaunay(points, furthest_site=True)
    assert tri.furthest_site
    s = tri.simplices
    corners = set(tingrow.ConvexHull(points).vertices.tolist())
    assert set(s.ravel().tolist()) == corners and len(s) == len(corners) - 2
    # Clockwise (Qhull's upper-hull facets), and every point in every circumcircle (exact).
    for a, b, c in s.tolist():
        assert orient(points[a], points[b], points[c]) < 0
        for q in corners - {a, b, c}:
            assert incircle(points[a], points[c], points[b], points[q]) >= 0
    for i, row in enumerate(tri.neighbors.tolist()):
        for k, j in enumerate(row):
            if j >= 0:
                assert set(s[i].tolist()) - {s[i][k]} <= set(s[j].tolist())
    if name in ("uniform-500", "gaussian-300"):  # unique: compare with Qhull
        assert triangle_set(s) == triangle_set(reference("Delaunay", points, furthest_site=True).simplices)


def test_furthest_site_voronoi_matches_scipy():
    points = uniform(300, seed=92)
    ours = tingrow.Voronoi(points, furthest_site=True)
    ref = reference("Voronoi", points, furthest_site=True)
    assert ours.furthest_site and len(ours.regions) == len(points)
    assert sorted(map(tuple, np.round(ours.vertices, 9).tolist())) == sorted(map(tuple, np.round(ref.vertices, 9).tolist()))
    assert {frozenset(p) for p in ours.ridge_points.tolist()} == {frozenset(p) for p in ref.ridge_points.tolist()}
    for p in range(len(points)):
        r1, r2 = ours.regions[ours.point_region[p]], ref.regions[ref.point_region[p]]
        assert len(r1) == len(r2) and (-1 in r1) == (-1 in r2)


def test_objects_pickle():
    points = uniform(300, seed=93)
    for obj in (tingrow.Voronoi(points), tingrow.ConvexHull(points), tingrow.Delaunay(points, furthest_site=True)):
        back = pickle.loads(pickle.dumps(obj))
        assert type(back) is type(obj)
        for name in ("vertices", "simplices"):
            if hasattr(obj, name) and getattr(obj, name) is not None:
                np.testing.assert_array_equal(getattr(back, name), getattr(obj, name))
