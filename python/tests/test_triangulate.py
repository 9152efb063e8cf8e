"""tingrow.triangulate: output conventions, input variants, options, errors, threads."""

from __future__ import annotations

import concurrent.futures
import math

import numpy as np
import pytest
from conftest import assert_valid, triangle_set, uniform

import tingrow


def orient(points, tri):
    """Float orientation of each triangle (fine for well-spread random points)."""
    a, b, c = (points[tri[:, k], :2].astype(float) for k in range(3))
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])


# --- output conventions ---------------------------------------------------------------------


def test_arrays_have_the_documented_shapes_dtypes_and_conventions():
    points = uniform(3000, seed=1)
    tri = tingrow.triangulate(points)
    assert_valid(points, tri.triangles)
    m = len(tri.triangles)
    assert tri.triangles.shape == (m, 3) and tri.triangles.dtype == np.int32
    assert tri.halfedges.shape == (3 * m,) and tri.halfedges.dtype == np.int32
    assert tri.neighbors.shape == (m, 3) and tri.neighbors.dtype == np.int32
    assert tri.hull.dtype == np.int32 and tri.vertex_of.dtype == np.int32
    assert tri.triangles.flags.c_contiguous and tri.neighbors.flags.c_contiguous
    assert tri.points is points
    assert (orient(points, tri.triangles) > 0).all(), "triangles must be counter-clockwise"
    # m = 2V - H - 2 for a triangulation of V points with H on the hull.
    assert m == 2 * len(points) - len(tri.hull) - 2


def test_halfedges_are_twins_running_in_opposite_directions():
    points = uniform(2000, seed=2)
    tri = tingrow.triangulate(points)
    flat = tri.triangles.ravel()
    he = tri.halfedges
    e = np.arange(len(he))
    nxt = e - e % 3 + (e + 1) % 3
    inner = he >= 0
    assert (he[he[inner]] == e[inner]).all(), "twin of twin is itself"
    # e runs flat[e] -> flat[next(e)]; its twin runs the other way.
    assert (flat[e[inner]] == flat[nxt[he[inner]]]).all()
    assert (flat[nxt[inner]] == flat[he[inner]]).all()
    # Hull half-edges are exactly the hull's edges, counter-clockwise.
    hull_edges = {(int(a), int(b)) for a, b in zip(tri.hull, np.roll(tri.hull, -1))}
    boundary = {(int(flat[i]), int(flat[nxt[i]])) for i in np.flatnonzero(~inner)}
    assert boundary == hull_edges


def test_neighbors_are_opposite_each_vertex():
    points = uniform(2000, seed=3)
    tri = tingrow.triangulate(points)
    t = tri.triangles
    for i in range(len(t)):
        for k in range(3):
            j = tri.neighbors[i, k]
            edge = {int(t[i, (k + 1) % 3]), int(t[i, (k + 2) % 3])}
            if j < 0:
                continue
            assert edge <= set(map(int, t[j])), "neighbour shares the edge opposite vertex k"
            assert int(t[i, k]) not in set(map(int, t[j]))
    assert tri.neighbors is tri.neighbors, "computed once, then cached"


def test_hull_is_counter_clockwise_and_keeps_collinear_boundary_points():
    # A square with points along its edges: all boundary points are hull vertices.
    side = np.linspace(0.0, 1.0, 6)
    boundary = np.concatenate(
        [np.c_[side, 0 * side], np.c_[1 + 0 * side, side], np.c_[side, 1 + 0 * side], np.c_[0 * side, side]]
    )
    points = np.unique(np.vstack([boundary, uniform(50, seed=4) * 0.8 + 0.1]), axis=0)
    tri = tingrow.triangulate(points)
    assert_valid(points, tri.triangles)
    on_boundary = {i for i, (x, y) in enumerate(points) if x in (0, 1) or y in (0, 1)}
    assert set(map(int, tri.hull)) == on_boundary
    h = points[tri.hull]
    area2 = np.sum(h[:, 0] * np.roll(h[:, 1], -1) - np.roll(h[:, 0], -1) * h[:, 1])
    assert area2 > 0, "hull is counter-clockwise"


def test_stats_agree_with_the_arrays():
    points = np.vstack([uniform(1000, seed=5), uniform(10, seed=5)])  # 10 duplicates
    tri = tingrow.triangulate(points)
    assert_valid(points, tri.triangles)
    s = tri.stats
    assert s.algorithm == "growth"
    assert s.input_points == 1010 and s.duplicates == 10 and s.vertices == 1000
    assert s.triangles == len(tri.triangles) and s.hull_vertices == len(tri.hull)
    assert 0.0 <= s.exact_share() <= 1.0
    d = s.as_dict()
    assert d["vertices"] == 1000 and set(d["seconds"]) == {"index", "hull", "growth", "output"}
    assert set(d["predicates"]) == {"orient", "orient_exact", "incircle", "incircle_exact"}
    assert "Triangulation(1010 points, 1000 vertices" in repr(tri)


def test_to_matplotlib_gives_the_same_triangles_and_matching_halfedges():
    points = uniform(500, seed=6)
    tri = tingrow.triangulate(points)
    mtri = tri.to_matplotlib()
    np.testing.assert_array_equal(mtri.triangles, tri.triangles)
    np.testing.assert_array_equal(mtri.x, points[:, 0])
    # matplotlib's own neighbours are per edge triangles[t, j] -> triangles[t, j + 1], the
    # half-edge layout: an independent check of `halfedges`.
    he = tri.halfedges
    expected = np.where(he >= 0, he // 3, -1).reshape(-1, 3)
    np.testing.assert_array_equal(mtri.neighbors, expected)


# --- duplicates -----------------------------------------------------------------------------


def test_duplicate_policies_choose_the_documented_representative():
    base = uniform(200, seed=7)
    z = np.arange(200, dtype=float)
    xyz = np.c_[base, z]
    # Point 0 is repeated at rows 200 (z = 500) and 201 (z = -5).
    xyz = np.vstack([xyz, [base[0, 0], base[0, 1], 500.0], [base[0, 0], base[0, 1], -5.0]])
    expected = {"first": 0, "last": 201, "highest": 200, "lowest": 201}
    for policy, rep in expected.items():
        tri = tingrow.triangulate(xyz, duplicates=policy)
        assert_valid(xyz, tri.triangles)
        assert tri.vertex_of[0] == tri.vertex_of[200] == tri.vertex_of[201] == rep
        used = set(np.unique(tri.triangles))
        assert rep in used and not ({0, 200, 201} - {rep}) & used
        others = np.delete(np.arange(len(xyz)), [0, 200, 201])
        assert (tri.vertex_of[others] == others).all()


def test_z_policies_need_z():
    with pytest.raises(tingrow.MissingZError, match="z") as info:
        tingrow.triangulate(uniform(10), duplicates="highest")
    assert info.value.kind == "missing-z"


def test_many_duplicates_of_few_points():
    points = np.repeat(uniform(5, seed=8), 1000, axis=0)
    tri = tingrow.triangulate(points)
    assert_valid(points, tri.triangles)
    assert tri.stats.vertices == 5 and tri.stats.duplicates == 4995


# --- algorithms -----------------------------------------------------------------------------


@pytest.mark.parametrize("algorithm", ["paper-a", "paper-b", "paper-c"])
def test_paper_algorithms_give_the_same_triangles(algorithm):
    points = uniform(400, seed=9)
    growth = tingrow.triangulate(points)
    paper = tingrow.triangulate(points, algorithm=algorithm)
    assert paper.stats.algorithm == algorithm
    assert_valid(points, paper.triangles)
    assert triangle_set(paper.triangles) == triangle_set(growth.triangles)


def test_unknown_option_names_list_the_allowed_values():
    with pytest.raises(ValueError, match=r"algorithm: unknown value 'qhull' \(expected one of: growth, paper-a"):
        tingrow.triangulate(uniform(10), algorithm="qhull")
    with pytest.raises(ValueError, match=r"duplicates: .*first, last, highest, lowest"):
        tingrow.triangulate(uniform(10), duplicates="mean")
    with pytest.raises(ValueError, match="threads"):
        tingrow.triangulate(uniform(10), threads=-1)
    with pytest.raises(TypeError, match="progress must be a callable"):
        tingrow.triangulate(uniform(10), progress=3)


@pytest.mark.parametrize("threads", [0, 1, 2])
def test_thread_counts_give_the_same_triangles(threads):
    points = uniform(20000, seed=10)
    tri = tingrow.triangulate(points, threads=threads)
    assert_valid(points, tri.triangles)
    assert triangle_set(tri.triangles) == triangle_set(tingrow.triangulate(points, threads=1).triangles)


# --- input variants -------------------------------------------------------------------------

BASE = np.random.default_rng(11).integers(-1000, 1000, size=(3000, 2))


def reference():
    points = BASE.astype(np.float64)
    return points, tingrow.triangulate(points)


def variants():
    c = BASE.astype(np.float64)
    readonly = c.copy()
    readonly.flags.writeable = False
    wide = np.zeros((len(c), 5))
    wide[:, 1] = c[:, 0]
    wide[:, 3] = c[:, 1]
    unaligned_buffer = np.zeros(len(c) * 16 + 1, dtype=np.uint8)
    unaligned = np.frombuffer(unaligned_buffer.data, dtype=np.float64, count=2 * len(c), offset=1)
    unaligned = unaligned.reshape(-1, 2)
    unaligned[:] = c
    out = {
        "float64": c,
        "float32": c.astype(np.float32),
        "float16": c.astype(np.float16),  # integers up to 2048 are exact in float16
        "big-endian": c.astype(">f8"),
        "int64": BASE.astype(np.int64),
        "int32": BASE.astype(np.int32),
        "int16": BASE.astype(np.int16),
        "uint64-shifted": None,  # handled below: shifting changes coordinates, not topology
        "fortran": np.asfortranarray(c),
        "strided-columns": wide[:, 1::2],
        "readonly": readonly,
        "unaligned": unaligned,
        "list": c.tolist(),
        "tuple": tuple(map(tuple, c.tolist())),
        "list-of-ints": BASE.tolist(),
        "with-z": np.c_[c, np.arange(len(c))],
    }
    del out["uint64-shifted"]
    return out


@pytest.mark.parametrize("name", list(variants()))
def test_dtype_and_layout_variants_give_identical_triangles(name):
    points = variants()[name]
    _, expected = reference()
    tri = tingrow.triangulate(points)
    assert_valid(points, tri.triangles)
    np.testing.assert_array_equal(tri.triangles, expected.triangles)
    np.testing.assert_array_equal(tri.halfedges, expected.halfedges)
    np.testing.assert_array_equal(tri.vertex_of, expected.vertex_of)


@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.uint32, np.uint64, np.int8])
def test_small_and_unsigned_integer_dtypes(dtype):
    rng = np.random.default_rng(12)
    points = rng.integers(0, 100, size=(500, 2)).astype(dtype)
    tri = tingrow.triangulate(points)
    assert_valid(points, tri.triangles)
    expected = tingrow.triangulate(points.astype(np.float64))
    np.testing.assert_array_equal(tri.triangles, expected.triangles)


def test_reversed_and_sliced_views_triangulate_the_view():
    c = uniform(4000, seed=13)
    for view in (c[::-1], c[::3], c[100:2100]):
        tri = tingrow.triangulate(view)
        assert_valid(view, tri.triangles)
        expected = tingrow.triangulate(np.ascontiguousarray(view))
        np.testing.assert_array_equal(tri.triangles, expected.triangles)


def test_the_input_is_not_modified_and_repeated_calls_agree():
    points = uniform(5000, seed=14)
    saved = points.copy()
    first = tingrow.triangulate(points)
    for _ in range(30):
        again = tingrow.triangulate(points)
        np.testing.assert_array_equal(again.triangles, first.triangles)
    np.testing.assert_array_equal(points, saved)
    assert_valid(points, first.triangles)


def test_output_arrays_are_independent_of_each_other_and_of_the_input():
    points = uniform(100, seed=15)
    tri = tingrow.triangulate(points)
    assert not np.shares_memory(tri.triangles, points)
    assert not np.shares_memory(tri.triangles, tri.halfedges)
    assert tri.triangles.flags.writeable and tri.triangles.flags.owndata is False  # engine buffer
    tri.triangles[0, 0] = -7  # writable, owned by the result only
    assert tingrow.triangulate(points).triangles[0, 0] != -7


# --- huge and tiny coordinates --------------------------------------------------------------


@pytest.mark.parametrize("exponent", [-1000, -500, 500, 1000])
def test_power_of_two_scaled_inputs_give_identical_triangles(exponent):
    points = uniform(3000, seed=16) - 0.5
    scaled = np.ldexp(points, exponent)
    assert np.all(np.isfinite(scaled)) and np.count_nonzero(scaled) == scaled.size
    tri = tingrow.triangulate(scaled)
    assert_valid(scaled, tri.triangles)
    np.testing.assert_array_equal(tri.triangles, tingrow.triangulate(points).triangles)
    assert tri.stats.scale_exponent != 0


@pytest.mark.parametrize("factor", [1e-315, 1e-300, 1e-200, 1e200, 1e300])
def test_decimal_scaled_inputs_are_valid(factor):
    points = (uniform(3000, seed=17) - 0.5) * factor
    tri = tingrow.triangulate(points)
    assert_valid(points, tri.triangles)


def test_large_offsets_as_in_projected_lidar_coordinates():
    # Millimetre-quantised coordinates around (85 000, 447 000): many near-degenerate tests.
    rng = np.random.default_rng(18)
    points = np.round(rng.random((20000, 2)) * 50, 3) + [85_000.0, 447_000.0]
    tri = tingrow.triangulate(points)
    assert_valid(points, tri.triangles)


def test_a_spread_beyond_the_exact_range_is_a_clear_error():
    points = [[1e-200, 0.0], [1e200, 0.0], [0.0, 1.0]]
    with pytest.raises(tingrow.CoordinateSpreadError) as info:
        tingrow.triangulate(points)
    assert info.value.kind == "coordinate-spread" and info.value.bits > info.value.max


# --- degenerate inputs ----------------------------------------------------------------------


def test_integer_grid_cocircular_everywhere():
    g = np.array([(x, y) for x in range(60) for y in range(40)], dtype=float)
    tri = tingrow.triangulate(g)
    assert_valid(g, tri.triangles)
    assert len(tri.triangles) == 2 * 59 * 39


def test_points_on_a_circle_plus_centre():
    angle = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    points = np.r_[np.c_[np.cos(angle), np.sin(angle)], [[0.0, 0.0]]]
    tri = tingrow.triangulate(points)
    assert_valid(points, tri.triangles)


def test_collinear_runs_inside_and_on_the_hull():
    t = np.linspace(0, 1, 500)
    points = np.r_[np.c_[t, t], np.c_[t, 1 - t], np.c_[t, 0 * t], [[0.5, 0.9]]]
    tri = tingrow.triangulate(points)
    assert_valid(points, tri.triangles)


def test_three_points_and_a_single_triangle():
    tri = tingrow.triangulate([[0, 0], [0, 1], [1, 0]])
    assert tri.triangles.tolist()[0] in ([0, 2, 1], [2, 1, 0], [1, 0, 2])  # the CCW rotations
    assert tri.neighbors.tolist() == [[-1, -1, -1]]
    assert tri.halfedges.tolist() == [-1, -1, -1]
    assert_valid([[0, 0], [0, 1], [1, 0]], tri.triangles)


# --- errors ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("points", "error", "kind"),
    [
        (np.empty((0, 2)), tingrow.TooFewPointsError, "too-few-points"),
        ([[0, 0], [1, 1]], tingrow.TooFewPointsError, "too-few-points"),
        ([[0, 0], [1, 1], [0, 0], [1, 1]], tingrow.TooFewPointsError, "too-few-points"),
        ([[0, 0], [1, 1], [2, 2], [3, 3]], tingrow.AllCollinearError, "all-collinear"),
        ([[0, 0], [1, 0], [math.inf, 1]], tingrow.NonFiniteError, "non-finite"),
    ],
)
def test_degenerate_sets_raise_the_named_subclass(points, error, kind):
    with pytest.raises(error) as info:
        tingrow.triangulate(points)
    assert isinstance(info.value, tingrow.TriangulationError)
    assert isinstance(info.value, ValueError)
    assert info.value.kind == kind


def test_non_finite_error_names_the_row():
    points = uniform(100, seed=19)
    points[57, 1] = np.nan
    with pytest.raises(tingrow.NonFiniteError, match="point 57") as info:
        tingrow.triangulate(points)
    assert info.value.index == 57
    points[57, 1] = 0.5
    xyz = np.c_[points, np.ones(100)]
    xyz[12, 2] = np.inf  # z is checked only when a z policy uses it
    assert_valid(xyz, tingrow.triangulate(xyz).triangles)
    with pytest.raises(tingrow.NonFiniteError) as info:
        tingrow.triangulate(xyz, duplicates="lowest")
    assert info.value.index == 12


@pytest.mark.parametrize(
    "points",
    [[1.0, 2.0], [[1.0, 2.0, 3.0, 4.0]], np.zeros((3, 1)), np.zeros((2, 2, 2)), 5.0, np.zeros((4, 0))],
)
def test_wrong_shapes_are_value_errors_naming_the_expected_shape(points):
    with pytest.raises(ValueError, match=r"\(n, 2\) or \(n, 3\)"):
        tingrow.triangulate(points)


@pytest.mark.parametrize(
    "points",
    [
        np.zeros((4, 2), dtype=bool),
        np.zeros((4, 2), dtype=complex),
        np.array([["a", "b"]] * 4),
        np.array([[1, 2]] * 4, dtype=object),
        None,
        "points",
    ],
)
def test_wrong_element_types_are_type_errors(points):
    with pytest.raises(TypeError, match=r"\(n, 2\) or \(n, 3\)"):
        tingrow.triangulate(points)


def test_ragged_lists_are_value_errors():
    with pytest.raises(ValueError, match=r"\(n, 2\) or \(n, 3\)"):
        tingrow.triangulate([[0, 0], [1, 0, 2], [3]])


def test_masked_arrays_are_refused():
    masked = np.ma.masked_array(uniform(10), mask=False)
    with pytest.raises(ValueError, match="masked"):
        tingrow.triangulate(masked)


def test_exceptions_pickle_with_their_fields():
    import pickle

    with pytest.raises(tingrow.NonFiniteError) as info:
        tingrow.triangulate([[0, 0], [1, 0], [0, math.nan]])
    again = pickle.loads(pickle.dumps(info.value))
    assert type(again) is tingrow.NonFiniteError and again.index == 2 and str(again) == str(info.value)


def test_random_small_inputs_never_crash():
    """Many small random inputs of every kind: a valid result or a typed error, never a crash."""
    rng = np.random.default_rng(20)
    specials = np.array([0.0, -0.0, 1.0, 1e-308, 5e-324, 1e308, np.nan, np.inf, -np.inf])
    for case in range(3000):
        n = int(rng.integers(0, 12))
        if case % 3 == 0:
            points = rng.integers(-2, 3, size=(n, 2)).astype(float)  # many ties and collinear sets
        elif case % 3 == 1:
            with np.errstate(over="ignore"):
                points = rng.choice(specials, size=(n, 2)) * rng.choice([1.0, 2.0, 3.0], size=(n, 2))
        else:
            points = rng.normal(size=(n, 2)) * 10.0 ** rng.integers(-300, 300)
        try:
            tri = tingrow.triangulate(points)
        except tingrow.TriangulationError:
            continue
        assert_valid(points, tri.triangles)


# --- concurrency ----------------------------------------------------------------------------


def test_several_threads_triangulating_at_once():
    inputs = [uniform(40000, seed=100 + k) for k in range(6)]
    sequential = [tingrow.triangulate(p).triangles for p in inputs]
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda p: tingrow.triangulate(p).triangles, inputs + inputs))
    for k, tri in enumerate(results):
        np.testing.assert_array_equal(tri, sequential[k % len(inputs)])
    for p, tri in zip(inputs, sequential):
        assert_valid(p, tri)


def test_threads_share_one_input_array():
    points = uniform(30000, seed=21)
    points.flags.writeable = False
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda _: tingrow.triangulate(points).triangles, range(8)))
    for tri in results[1:]:
        np.testing.assert_array_equal(tri, results[0])
    assert_valid(points, results[0])


def test_the_gil_is_released_during_the_run():
    # While one thread triangulates, a progress callback from its run can observe that another
    # Python thread made progress meanwhile: only possible if the run does not hold the GIL.
    import threading

    points = uniform(400_000, seed=22)
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(1)
            stop.wait(0.0005)

    seen = []
    thread = threading.Thread(target=ticker)
    thread.start()
    try:
        tri = tingrow.triangulate(points, progress=lambda done, total: seen.append(len(ticks)))
    finally:
        stop.set()
        thread.join()
    assert len(seen) >= 2
    assert seen[-1] > seen[0], "the other thread ran while the engine worked"
    assert len(tri.triangles) == 2 * len(points) - len(tri.hull) - 2


def test_triangulations_pickle_for_multiprocessing_and_caches():
    import pickle

    points = uniform(2000, seed=23)
    tri = tingrow.triangulate(points)
    again = pickle.loads(pickle.dumps(tri))
    assert type(again) is tingrow.Triangulation
    for name in ("points", "triangles", "halfedges", "hull", "vertex_of", "neighbors"):
        np.testing.assert_array_equal(getattr(again, name), getattr(tri, name))
    assert again.stats.as_dict() == tri.stats.as_dict()
    assert pickle.loads(pickle.dumps(tri.stats)).as_dict() == tri.stats.as_dict()
    assert_valid(again.points, again.triangles)
