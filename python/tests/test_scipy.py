"""tingrow.Delaunay against scipy.spatial.Delaunay (Qhull), which runs only as a reference."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.interpolate
import scipy.spatial
from conftest import ForbiddenLibraryCall, assert_valid, reference_delaunay, triangle_set, uniform

import tingrow


def general_position_inputs():
    rng = np.random.default_rng(30)
    return {
        "uniform-100": uniform(100, seed=31),
        "uniform-5000": uniform(5000, seed=32),
        "uniform-50000": uniform(50000, seed=33),
        "gaussian-5000": rng.normal(size=(5000, 2)),
        "clustered-5000": np.concatenate([rng.normal(c, 0.01, size=(1000, 2)) for c in rng.random((5, 2))]),
    }


GENERAL = general_position_inputs()


def ccw(points, simplices):
    """Simplices re-ordered counter-clockwise (for validating scipy's output)."""
    a, b, c = (points[simplices[:, k]] for k in range(3))
    o = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    out = simplices.copy()
    out[o < 0] = out[o < 0][:, [0, 2, 1]]
    return out


def neighbour_sets(simplices, neighbors):
    """For each triangle (as a sorted triple), the set of its neighbours (as sorted triples)."""
    keys = [tuple(sorted(map(int, t))) for t in simplices]
    return {keys[i]: {keys[j] for j in neighbors[i] if j >= 0} for i in range(len(keys))}


# --- the class ------------------------------------------------------------------------------


def test_is_an_instance_of_scipys_class_with_scipys_field_types():
    points = GENERAL["uniform-5000"]
    tri = tingrow.Delaunay(points)
    assert isinstance(tri, scipy.spatial.Delaunay)
    ref = reference_delaunay(points)
    for name, value in vars(ref).items():
        ours = getattr(tri, name)
        assert type(ours) is type(value), name
        if isinstance(value, np.ndarray):
            assert ours.dtype == value.dtype and ours.ndim == value.ndim, name
            assert ours.flags.c_contiguous, name
    assert tri.points is tri._points and tri.points.dtype == np.double
    assert tri.npoints == len(points) and tri.ndim == 2 and tri.nsimplex == len(tri.simplices)
    np.testing.assert_array_equal(tri.min_bound, points.min(axis=0))
    np.testing.assert_array_equal(tri.max_bound, points.max(axis=0))
    assert tri.triangulation.stats.vertices == len(points)
    assert_valid(points, tri.simplices)


def test_qhull_is_never_called():
    points = GENERAL["uniform-100"]
    with pytest.raises(ForbiddenLibraryCall):
        scipy.spatial.Delaunay(points)  # the suite's guard is active
    with pytest.raises(ForbiddenLibraryCall):
        scipy.interpolate.LinearNDInterpolator(points, points[:, 0])  # would call Qhull itself
    tri = tingrow.Delaunay(points)  # ... and ours runs without it
    f = scipy.interpolate.LinearNDInterpolator(tri, points[:, 0])
    assert np.isfinite(f(0.5, 0.5))
    assert_valid(points, tri.simplices)


# --- identical to scipy on general-position input -------------------------------------------


@pytest.mark.parametrize("name", list(GENERAL))
def test_identical_triangles_neighbours_and_hull(name):
    points = GENERAL[name]
    ours = tingrow.Delaunay(points)
    ref = reference_delaunay(points)
    assert_valid(points, ours.simplices)
    assert len(ref.coplanar) == 0, "a general-position input keeps every point in scipy"
    assert triangle_set(ours.simplices) == triangle_set(ref.simplices)
    assert neighbour_sets(ours.simplices, ours.neighbors) == neighbour_sets(ref.simplices, ref.neighbors)
    assert {frozenset(e) for e in ours.convex_hull.tolist()} == {frozenset(e) for e in ref.convex_hull.tolist()}
    indptr, indices = ours.vertex_neighbor_vertices
    rptr, rind = ref.vertex_neighbor_vertices
    assert indptr.dtype == rptr.dtype and indices.dtype == rind.dtype
    for v in range(len(points)):
        assert set(indices[indptr[v] : indptr[v + 1]]) == set(rind[rptr[v] : rptr[v + 1]])


@pytest.mark.parametrize("name", ["uniform-5000", "gaussian-5000", "clustered-5000"])
def test_identical_linear_interpolation(name):
    points = GENERAL[name]
    rng = np.random.default_rng(34)
    values = np.sin(points[:, 0] * 3) + points[:, 1] ** 2 + rng.normal(size=len(points))
    lo, hi = points.min(axis=0), points.max(axis=0)
    span = hi - lo
    xi = rng.random((20000, 2)) * span * 1.2 + lo - 0.1 * span  # some outside the hull
    xi = np.r_[xi, points[::7]]  # and some exactly on vertices
    ours = tingrow.Delaunay(points)
    assert_valid(points, ours.simplices)
    got = scipy.interpolate.LinearNDInterpolator(ours, values)(xi)
    expected = scipy.interpolate.LinearNDInterpolator(reference_delaunay(points), values)(xi)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(expected))
    assert np.isnan(got).any() and (~np.isnan(got)).sum() > 5000
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12 * np.abs(values).max())
    # Vector-valued data and fill_value work the same way.
    vec = np.c_[values, -values]
    got2 = scipy.interpolate.LinearNDInterpolator(ours, vec, fill_value=-99.0)(xi[:500])
    exp2 = scipy.interpolate.LinearNDInterpolator(reference_delaunay(points), vec, fill_value=-99.0)(xi[:500])
    np.testing.assert_allclose(got2, exp2, rtol=1e-12, atol=1e-12 * np.abs(values).max())


def test_identical_clough_tocher_interpolation():
    points = GENERAL["uniform-5000"]
    values = np.sin(points[:, 0] * 6) * np.cos(points[:, 1] * 4)
    xi = np.random.default_rng(35).random((5000, 2))
    ours = tingrow.Delaunay(points)
    assert_valid(points, ours.simplices)
    got = scipy.interpolate.CloughTocher2DInterpolator(ours, values)(xi)
    expected = scipy.interpolate.CloughTocher2DInterpolator(reference_delaunay(points), values)(xi)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(expected))
    # Gradients are estimated iteratively over each vertex's neighbours, whose order differs.
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9)


def test_find_simplex_and_tsearch_locate_the_same_triangles():
    points = GENERAL["gaussian-5000"]
    ours = tingrow.Delaunay(points)
    ref = reference_delaunay(points)
    assert_valid(points, ours.simplices)
    xi = np.random.default_rng(36).normal(size=(20000, 2)) * 1.5
    s_ours = ours.find_simplex(xi)
    s_ref = ref.find_simplex(xi)
    assert s_ours.dtype == np.intc
    np.testing.assert_array_equal(s_ours < 0, s_ref < 0)
    inside = s_ours >= 0
    ours_keys = [tuple(sorted(t)) for t in ours.simplices[s_ours[inside]].tolist()]
    ref_keys = [tuple(sorted(t)) for t in ref.simplices[s_ref[inside]].tolist()]
    assert ours_keys == ref_keys
    np.testing.assert_array_equal(ours.find_simplex(xi[:300], bruteforce=True), s_ours[:300])
    np.testing.assert_array_equal(scipy.spatial.tsearch(ours, xi[:300]), s_ours[:300])
    assert ours.find_simplex(xi.reshape(100, 200, 2)).shape == (100, 200)


def test_transform_gives_barycentric_coordinates():
    points = GENERAL["uniform-5000"]
    tri = tingrow.Delaunay(points)
    assert_valid(points, tri.simplices)
    T = tri.transform
    assert T.shape == (tri.nsimplex, 3, 2)
    for j in range(3):
        x = points[tri.simplices[:, j]]
        c = np.einsum("ijk,ik->ij", T[:, :2, :], x - T[:, 2, :])
        c = np.c_[c, 1 - c.sum(axis=1)]
        np.testing.assert_allclose(c, np.eye(3)[np.full(tri.nsimplex, j)], atol=1e-9)


def test_equations_are_the_lifted_facets_with_scipys_sign():
    points = GENERAL["uniform-5000"]
    tri = tingrow.Delaunay(points)
    assert_valid(points, tri.simplices)
    eq = tri.equations
    assert eq.shape == (tri.nsimplex, 4)
    np.testing.assert_allclose(np.linalg.norm(eq[:, :3], axis=1), 1.0)
    assert (eq[:, 2] < 0).all(), "normals point down, out of the lower hull, as in Qhull"
    lifted = tri.lift_points(points)
    for j in range(3):
        d = np.einsum("ij,ij->i", eq[:, :3], lifted[tri.simplices[:, j]]) + eq[:, 3]
        np.testing.assert_allclose(d, 0.0, atol=1e-12)
    centroid = tri.lift_points(points[tri.simplices].mean(axis=1))
    assert (np.einsum("ij,ij->i", eq[:, :3], centroid) + eq[:, 3] > 0).all()
    ref = reference_delaunay(points)
    assert np.isfinite(tri.paraboloid_scale) and tri.paraboloid_scale > 0
    assert np.sign(ref.paraboloid_scale) == np.sign(tri.paraboloid_scale)


def test_duplicates_are_listed_in_coplanar():
    base = GENERAL["uniform-5000"][:1000]
    points = np.r_[base, base[:40], base[:3]]
    tri = tingrow.Delaunay(points)
    assert_valid(points, tri.simplices)
    assert tri.coplanar.dtype == np.intc and tri.coplanar.shape == (43, 3)
    for point, simplex, vertex in tri.coplanar:
        assert (points[point] == points[vertex]).all() and point != vertex
        assert vertex in tri.simplices[simplex]
    assert set(tri.coplanar[:, 0]) == set(range(1000, 1043))
    ref = reference_delaunay(points)
    assert len(ref.coplanar) == 43, "scipy lists the same number of merged points"
    # Merged points still interpolate: scipy reads vertex_to_simplex through coplanar.
    assert (tri.vertex_to_simplex[tri.simplices.ravel()] >= 0).all()


# --- degenerate input: valid where scipy drops points or fails ------------------------------


def circle(n):
    angle = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.c_[np.cos(angle), np.sin(angle)]


def near_duplicates():
    p = uniform(2000, seed=37)
    return np.r_[p, p[:500] + 1e-14]


DEGENERATE = {
    "circle": circle(5000),
    "near-duplicates": near_duplicates(),
    "tiny-1e-300": uniform(2000, seed=38) * 1e-300,
    "huge-1e300": uniform(2000, seed=39) * 1e300,
    "quantised-tile": np.round(uniform(20000, seed=40) * 50, 3) + [85_000.0, 447_000.0],
    # Random doubles, but far from the origin as projected LiDAR coordinates are: Qhull leaves
    # edges that fail the exact empty-circle test.
    "offset-5000": np.random.default_rng(42).random((5000, 2)) * 100 + [85_000.0, 447_000.0],
}


@pytest.mark.parametrize("name", list(DEGENERATE))
def test_valid_where_scipy_drops_points_or_fails(name):
    points = DEGENERATE[name]
    tri = tingrow.Delaunay(points)
    assert_valid(points, tri.simplices)
    assert tri.triangulation.stats.vertices == len(np.unique(points, axis=0)), "no point dropped"
    try:
        ref = reference_delaunay(points)
    except scipy.spatial.QhullError:
        return  # scipy fails outright (QH6019 on these scales)
    report = tingrow.check(points, ccw(points, ref.simplices))
    assert not report.is_valid(), "scipy's answer is not the Delaunay triangulation of all points"


@pytest.mark.parametrize(
    "points",
    [
        np.array([(x, y) for x in range(80) for y in range(80)], dtype=float),
        np.r_[circle(3000), [[0.0, 0.0]]],
        np.r_[np.c_[np.linspace(0, 1, 300), np.zeros(300)], [[0.5, 1e-9]]],
        np.r_[uniform(1000, seed=41), uniform(1000, seed=41)[:200]],
    ],
    ids=["grid", "circle-and-centre", "line-and-one-point", "exact-duplicates"],
)
def test_valid_on_other_degenerate_input(points):
    tri = tingrow.Delaunay(points)
    assert_valid(points, tri.simplices)
    linear = lambda p: p[:, 0] * 2 - p[:, 1]  # noqa: E731
    interpolate = scipy.interpolate.LinearNDInterpolator(tri, linear(points))
    # Inside every triangle scipy's interpolator over tingrow's triangles is the linear function.
    centroids = points[tri.simplices].mean(axis=1)
    np.testing.assert_allclose(interpolate(centroids), linear(centroids), atol=1e-9)
    # At the input points themselves scipy's walk can give up (NaN) where its float
    # barycentric test puts a vertex a rounding error outside every triangle it tries, as on
    # the 3000 points of one circle, whose fan triangles are 0.1 degrees wide; which vertices
    # it gives up on depends on the triangles' order. Wherever it answers the answer is right,
    # and it answers at least as often as over scipy's own Delaunay (Qhull) of the same points.
    got = interpolate(points)
    answered = np.isfinite(got)
    np.testing.assert_allclose(got[answered], linear(points)[answered], atol=1e-9)
    qhull = scipy.interpolate.LinearNDInterpolator(reference_delaunay(points), linear(points))(points)
    assert answered.sum() >= np.isfinite(qhull).sum()


# --- input and errors -----------------------------------------------------------------------


def test_inputs_are_converted_like_scipy():
    points = GENERAL["uniform-100"]
    for variant in (points.astype(np.float32), points.tolist(), np.asfortranarray(points)):
        tri = tingrow.Delaunay(variant)
        assert tri.points.dtype == np.double and tri.points.flags.c_contiguous
        np.testing.assert_array_equal(tri.points, np.asarray(variant, dtype=np.double))
        assert_valid(tri.points, tri.simplices)
    assert tingrow.Delaunay(points).points is points, "contiguous doubles are not copied"


def test_three_columns_point_to_triangulate():
    xyz = np.c_[GENERAL["uniform-100"], np.zeros(100)]
    with pytest.raises(ValueError, match=r"2-D drop-in.*shape \(100, 3\).*tingrow\.triangulate\(points\)"):
        tingrow.Delaunay(xyz)


def test_unsupported_scipy_options_are_clear_errors():
    points = GENERAL["uniform-100"]
    with pytest.raises(ValueError, match=r"'QJ' \(joggle\).*exact.*remove the option"):
        tingrow.Delaunay(points, qhull_options="QJ")
    with pytest.raises(ValueError, match=r"'Qi' is not an option tingrow.ConvexHull can honour.*accepts"):
        tingrow.ConvexHull(points, qhull_options="Qi")
    with pytest.raises(ValueError, match=r"'Qz' is incompatible with incremental mode"):
        tingrow.Voronoi(points, incremental=True, qhull_options="Qbb Qz")
    with pytest.raises(ValueError, match="2-dimensional"):
        tingrow.Voronoi(np.zeros((2, 5, 2)))
    tri = tingrow.Delaunay(points, qhull_options=b"Qbb Qc Qz Q12 Qt Pp")  # met by construction
    assert_valid(points, tri.simplices)
    with pytest.raises(RuntimeError, match="incremental mode not enabled"):
        tri.add_points([[0.5, 0.5]])  # as scipy: only in incremental mode
    tri.close()  # harmless, as in scipy


def test_degenerate_sets_raise_the_triangulation_errors():
    with pytest.raises(tingrow.AllCollinearError):
        tingrow.Delaunay([[0, 0], [1, 1], [2, 2]])
    with pytest.raises(ValueError, match=r"\(n, 2\) or \(n, 3\)"):
        tingrow.Delaunay(np.zeros((5, 4)))
    with pytest.raises(ValueError, match="masked"):
        tingrow.Delaunay(np.ma.masked_array(np.zeros((5, 2))))


def test_options_are_passed_to_the_engine():
    base = GENERAL["uniform-100"]
    points = np.r_[base, base[:1]]
    tri = tingrow.Delaunay(points, duplicates="last", algorithm="paper-c")
    assert_valid(points, tri.simplices)
    assert tri.triangulation.stats.algorithm == "paper-c"
    assert tri.coplanar.tolist()[0][0] == 0 and tri.coplanar.tolist()[0][2] == 100


def test_delaunay_plot_2d_draws_ours():
    import matplotlib.pyplot as plt

    points = GENERAL["uniform-100"]
    tri = tingrow.Delaunay(points)
    assert_valid(points, tri.simplices)
    fig = scipy.spatial.delaunay_plot_2d(tri)
    plt.close(fig)


def test_pickles_like_scipys_object():
    import pickle

    points = GENERAL["uniform-5000"]
    tri = pickle.loads(pickle.dumps(tingrow.Delaunay(points)))
    assert isinstance(tri, tingrow.Delaunay)
    assert_valid(points, tri.simplices)
    values = points[:, 0] - points[:, 1]
    got = scipy.interpolate.LinearNDInterpolator(tri, values)(points[:50] * 0.9 + 0.05)
    np.testing.assert_allclose(got, (points[:50] * 0.9 + 0.05) @ [1.0, -1.0], atol=1e-12)
