"""The drop-ins for ``scipy.spatial.Delaunay``, ``Voronoi`` and ``ConvexHull`` (2-D), computed
by tingrow, never by Qhull.

Every decision (which triangles, which Voronoi vertices coincide, which hull points are
corners, which facets a point sees) is an exact predicate of the Rust core; the only
constructed numbers are coordinates of Voronoi vertices (circumcentres, each with a proven
error bound in ``vertex_error``), hull lengths, areas and plane equations.

scipy's interpolators (``LinearNDInterpolator``, ``CloughTocher2DInterpolator``) and
``find_simplex`` accept a precomputed triangulation only if it is an instance of
``scipy.spatial.Delaunay``. This module's ``Delaunay`` is a subclass whose ``__init__`` never
calls Qhull: it runs ``tingrow.triangulate`` and fills the fields scipy's own methods read,
with scipy's conventions (``np.intc`` index arrays, C order, ``neighbors[i, k]`` opposite
vertex ``k``, -1 on the hull). Everything lazy (``transform``, ``vertex_to_simplex``,
``vertex_neighbor_vertices``, ``convex_hull``, ``find_simplex``) is scipy's inherited code
working on those fields. Tested with scipy 1.15 and 1.17 (python/scripts/test-scipy-versions.sh);
scipy before 1.15 is refused: its interpolators re-triangulate a precomputed Delaunay with Qhull.
"""

from __future__ import annotations

import contextlib
import gc
import math
import re

import numpy as np

try:
    import scipy
    import scipy.spatial
except ImportError as error:  # pragma: no cover - exercised only without scipy
    raise ImportError(
        "tingrow.Delaunay is a drop-in subclass of scipy.spatial.Delaunay and needs scipy "
        "(pip install scipy); tingrow.triangulate works without it"
    ) from error

from tingrow import _core

_MIN_SCIPY = (1, 15)
_scipy_version = tuple(int(part) for part in scipy.__version__.split(".")[:2])
if _scipy_version < _MIN_SCIPY:
    raise ImportError(
        f"tingrow.Delaunay needs scipy >= 1.15 (found {scipy.__version__}): older scipy's "
        "LinearNDInterpolator and CloughTocher2DInterpolator ignore a precomputed Delaunay and "
        "triangulate again with Qhull"
    )

__all__ = ["ConvexHull", "Delaunay", "Voronoi"]

# --- scipy's qhull_options ------------------------------------------------------------------

# Options tingrow meets by construction (there is no Qhull to pass them to): accepted, ignored.
_MET = {
    "Qbb": "scale the last coordinate (tingrow's predicates are exact at every scale)",
    "QbB": "scale to the unit cube (exact at every scale)",
    "Qt": "triangulated output (tingrow's output is always simplicial)",
    "Qx": "exact pre-merges (tingrow is exact)",
    "Q12": "allow wide facets (tingrow has none)",
    "Pp": "do not report precision problems (tingrow has none)",
}
_JOGGLE = re.compile(r"QJ[0-9.eE+-]*$")
_GOOD = re.compile(r"QG(-?)([0-9]+)$")
_INCREMENTAL_ERROR = "incremental mode not enabled or already closed"


def _options(qhull_options, default, owner, extra, *, incremental=False):
    """The set of scipy/Qhull options in force, after refusing the ones tingrow cannot honour.

    `extra` are the options this class gives meaning to (e.g. ``Qc``, ``Qz``); ``QGn`` is
    parsed by ConvexHull itself. A refused option raises ValueError saying what tingrow does
    instead: never a silent difference."""
    if qhull_options is None:
        tokens = list(default)
    else:
        if isinstance(qhull_options, bytes):
            qhull_options = qhull_options.decode("latin1")
        tokens = str(qhull_options).split()
    accepted = sorted(set(_MET) | set(extra))
    for token in tokens:
        if _JOGGLE.match(token):
            raise ValueError(
                f"qhull_options {token!r} (joggle) is a Qhull-only option that tingrow.{owner} "
                "cannot honour and does not need: tingrow is exact, so every distinct input "
                "point is used as it is (exact duplicates are merged and listed in coplanar); "
                "remove the option"
            )
        if token in _MET or token in extra or (owner == "ConvexHull" and _GOOD.match(token)):
            continue
        raise ValueError(
            f"qhull_options {token!r} is not an option tingrow.{owner} can honour: there is no "
            "Qhull, tingrow computes the exact result; the options it accepts are "
            + ", ".join(accepted)
            + (", QGn and QG-n" if owner == "ConvexHull" else "")
        )
    if incremental and "Qz" in tokens and qhull_options is not None:
        raise ValueError(
            "qhull_options 'Qz' is incompatible with incremental mode (as in scipy): the point "
            "at infinity would stay in the set"
        )
    if incremental:
        tokens = [t for t in tokens if t != "Qz"]
    return set(tokens)


def _points64(points, owner):
    """The points as C-contiguous doubles (no copy when they already are), shape (n, 2)."""
    if not np.ma.isMaskedArray(points):
        try:
            ndim = np.ndim(points)
        except ValueError:  # ragged: the core says so below
            ndim = 2
        if ndim != 2:
            raise ValueError(
                f"points must be a 2-dimensional array of shape (n, 2), got {ndim} dimensions "
                f"(tingrow.{owner} is the 2-D drop-in)"
            )
    array = _core._points_array(points, "points")
    if array.shape[1] == 3:
        raise ValueError(
            f"tingrow.{owner} is the 2-D drop-in for scipy.spatial.{owner}, but points has "
            f"shape {array.shape}; for x, y, z data use tingrow.triangulate(points), which "
            "triangulates x, y and carries z"
        )
    # Like scipy: the points as contiguous doubles (no copy if they already are); the
    # results are made of exactly these coordinates.
    return np.ascontiguousarray(array, dtype=np.double)


class _Incremental:
    """scipy's incremental mode: ``add_points(points, restart=False)`` and ``close()``.

    tingrow has no incremental engine: each ``add_points`` call computes the result for all
    the points so far again, exactly (the cost of one call is that of a fresh object over all
    of them: O(n) for n points in all). So
    ``restart`` changes nothing, and the result never depends on how the points were split
    into calls."""

    _incremental = False

    def add_points(self, points, restart=False):
        """Adds points (an (m, 2) array-like) and recomputes the result exactly.

        Raises RuntimeError, as scipy does, unless the object was made with
        ``incremental=True`` and not closed."""
        if not self._incremental:
            raise RuntimeError(_INCREMENTAL_ERROR)
        del restart  # the result is recomputed from all points either way
        new = _points64(points, type(self).__name__)
        self._build(np.concatenate([self._points, new]))

    def close(self):
        """Ends incremental mode (later ``add_points`` calls raise RuntimeError)."""
        self._incremental = False


@contextlib.contextmanager
def _no_gc():
    """The cyclic garbage collector paused (it would rescan the growing lists again and again)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def _neighbors_of(halfedges):
    """scipy's neighbours from Delaunator-style twins: entry k is across the edge opposite k."""
    he = np.asarray(halfedges).reshape(-1, 3)
    twin = he[:, [1, 2, 0]]
    return np.ascontiguousarray(np.where(twin >= 0, twin // 3, -1), dtype=np.intc)


def _bounds(points64):
    """scipy's ``min_bound`` and ``max_bound``, column by column (NumPy's ``min(axis=0)`` over
    an (n, 2) array is several times slower than two contiguous-stride reductions)."""
    x, y = points64[:, 0], points64[:, 1]
    return np.array([x.min(), y.min()]), np.array([x.max(), y.max()])


def _hull(points64, exclude=None):
    """The exact hull: (boundary CCW with collinear points, corner mask, duplicate pairs)."""
    h = _core._convex_hull(points64, exclude)
    return h["boundary"], h["corner"], h["duplicates"]


def _furthest_triangulation(points64):
    """The furthest-site triangles of the hull's corners (CCW), their twins, and the hull's
    [duplicate, kept] pairs. The rows are in one canonical order whatever the engine's: by
    their vertices in decreasing order, lexicographically (Qhull keeps a facet's vertices by
    decreasing id); so are the Voronoi vertices made from them."""
    boundary, corner, pairs = _hull(points64)
    corners = np.ascontiguousarray(boundary[corner], dtype=np.int32)
    triangles, halfedges = _core._furthest_site(points64, corners)
    key = -np.sort(-triangles.astype(np.int64), axis=1)
    order = np.lexsort((key[:, 2], key[:, 1], key[:, 0]))
    position = np.empty_like(order)
    position[order] = np.arange(order.size)
    triangles = np.ascontiguousarray(triangles[order])
    twins = halfedges.reshape(-1, 3)[order].astype(np.int64)
    twins = np.where(twins >= 0, 3 * position[twins // 3] + twins % 3, -1)
    return triangles, np.ascontiguousarray(twins.ravel(), dtype=halfedges.dtype), pairs


def _qhull_facet_layout(ccw, neighbors):
    """Furthest-site triangles laid out as Qhull lays out a facet: its vertices by decreasing
    index (Qhull keeps ``facet->vertices`` inverse sorted by vertex id; tingrow's ids are the
    point indices), the first two swapped where that order is counter-clockwise, so every row
    is clockwise (the orientation of Qhull's upper-hull facets). ``neighbors[i, k]`` follows
    vertex k. Only the order within a row changes; O(h) for h hull corners."""
    order = np.argsort(-ccw.astype(np.int64), axis=1, kind="stable")
    # A permutation of a counter-clockwise row keeps that orientation when it is even; the
    # three even permutations of (0, 1, 2) are its rotations.
    even = ((order[:, 1] - order[:, 0]) % 3) == 1
    order[even, :2] = order[even, 1::-1]
    simplices = np.ascontiguousarray(np.take_along_axis(ccw, order, axis=1), dtype=np.intc)
    neighbors = np.ascontiguousarray(np.take_along_axis(neighbors, order, axis=1), dtype=np.intc)
    return simplices, neighbors


class Delaunay(_Incremental, scipy.spatial.Delaunay):
    """Delaunay triangulation of 2-D points, computed exactly by tingrow.

    A subclass of ``scipy.spatial.Delaunay`` with the same attributes and methods, so
    ``LinearNDInterpolator(tri, values)``, ``CloughTocher2DInterpolator(tri, values)``,
    ``tri.find_simplex(xi)`` and ``tri.transform`` work unchanged. Differences from scipy:

    * every input point is a vertex except exact duplicates, which are listed in
      ``coplanar`` as ``[point, simplex, representative vertex]`` (Qhull drops points near
      others too, and fails on flat input with QH6154/QH6013);
    * the triangles are the Delaunay triangulation exactly (cocircular ties broken
      consistently), ``simplices`` counter-clockwise (for ``furthest_site=True`` clockwise,
      as Qhull's upper-hull facets, each row from its largest index down as Qhull lays out a
      facet's vertices, the first two swapped where needed for the orientation);
    * ``incremental=True``: each ``add_points`` call triangulates all points again, exactly
      (O(n), the cost of a fresh object); ``restart`` changes nothing;
    * ``qhull_options``: the options tingrow meets by construction (``Qbb``, ``Qc``, ``Qz``,
      ``Qt``, ``Qx``, ``Q12``, ``Pp``) are accepted; any other (``QJ`` joggle, ...) raises
      ValueError saying what tingrow does instead;
    * only 2-D: (n, 3) input raises ValueError pointing to ``tingrow.triangulate``;
    * degenerate input raises ``tingrow.TriangulationError`` subclasses (``ValueError``)
      instead of ``scipy.spatial.QhullError``.

    The keyword-only ``algorithm``, ``duplicates`` and ``threads`` are those of
    ``tingrow.triangulate``; ``triangulation`` holds its result (``stats``, ``hull``, ...;
    None for ``furthest_site=True``, which is computed from the exact hull).
    ``z`` (one value per point) is carried for ``duplicates="highest"``/``"lowest"`` and for
    ``triangulation.interpolate`` / ``tingrow.rasterize``; ``points`` stays (n, 2). It cannot
    be combined with ``incremental=True`` (``add_points`` takes no z) or
    ``furthest_site=True`` (ValueError).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.interpolate import LinearNDInterpolator
    >>> import tingrow
    >>> points = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    >>> tri = tingrow.Delaunay(points)
    >>> tri.simplices.dtype == np.intc, tri.simplices.shape
    (True, (2, 3))
    >>> int(tri.find_simplex([0.5, 0.5])) >= 0, int(tri.find_simplex([2.0, 2.0]))
    (True, -1)
    >>> f = LinearNDInterpolator(tri, points[:, 0] + 2 * points[:, 1])
    >>> float(f(0.25, 0.5))
    1.25
    """

    def __init__(
        self,
        points,
        furthest_site=False,
        incremental=False,
        qhull_options=None,
        *,
        z=None,
        algorithm="growth",
        duplicates="first",
        threads=1,
    ):
        options = _options(
            qhull_options,
            ("Qbb", "Qc", "Qz", "Q12"),
            "Delaunay",
            ("Qc", "Qz"),
            incremental=incremental,
        )
        self._list_coplanar = "Qc" in options
        self._engine = {"algorithm": algorithm, "duplicates": duplicates, "threads": threads}
        self.furthest_site = bool(furthest_site)
        self._incremental = bool(incremental)
        points64 = _points64(points, "Delaunay")
        self._z = None
        if z is not None:
            if incremental or furthest_site:
                raise ValueError(
                    "tingrow.Delaunay: z cannot be combined with "
                    + ("incremental=True (add_points takes no z)" if incremental else "furthest_site=True")
                    + "; triangulate all points with their z at once"
                )
            # z rides along for the duplicate policy and for interpolation
            # (self.triangulation.interpolate); .points stays (n, 2), scipy's meaning.
            z = np.asarray(z, dtype=np.double)
            if z.shape != (points64.shape[0],):
                raise ValueError(
                    f"z must have one value per point, shape ({points64.shape[0]},), "
                    f"got {z.shape}"
                )
            self._z = z
        self._build(points64)

    def _build(self, points64):
        if self.furthest_site:
            triangles, halfedges, _ = _furthest_triangulation(points64)
            simplices, neighbors = _qhull_facet_layout(triangles, _neighbors_of(halfedges))
            self.triangulation = None
            coplanar = np.empty((0, 3), dtype=np.intc)
        else:
            source = points64 if self._z is None else np.column_stack([points64, self._z])
            tri = _core.triangulate(source, **self._engine)
            self.triangulation = tri
            simplices = np.ascontiguousarray(tri.triangles, dtype=np.intc)
            neighbors = np.ascontiguousarray(tri.neighbors, dtype=np.intc)
            coplanar = (
                _coplanar(tri.vertex_of, simplices)
                if self._list_coplanar
                else np.empty((0, 3), dtype=np.intc)
            )
        self._fill(points64, simplices, neighbors, coplanar)

    def _fill(self, points64, simplices, neighbors, coplanar):
        """Sets every field scipy's Delaunay methods read (see FINDINGS: scipy interop)."""
        n = points64.shape[0]
        self._points = points64
        self.ndim = 2
        self.npoints = n
        self.min_bound, self.max_bound = _bounds(points64)
        self.simplices = simplices
        self.neighbors = neighbors
        self.nsimplex = simplices.shape[0]
        self.good = np.ones(self.nsimplex, dtype=np.intc)
        self.coplanar = coplanar
        self.paraboloid_scale, self.paraboloid_shift = _paraboloid(points64)
        self.equations = _equations(
            points64, simplices, self.paraboloid_scale, self.paraboloid_shift
        )
        self._transform = None
        self._vertex_to_simplex = None
        self._vertex_neighbor_vertices = None
        self._qhull = None


class Voronoi(_Incremental, scipy.spatial.Voronoi):
    """Voronoi diagram of 2-D points, the exact dual of tingrow's Delaunay triangulation.

    A subclass of ``scipy.spatial.Voronoi`` with scipy's fields and conventions: ``vertices``
    (k, 2), ``ridge_points`` (r, 2) ``np.intc``, ``ridge_vertices`` (list of ``[i, j]``, -1 for
    the infinite end of a ridge), ``regions`` (lists of vertex indices, -1 where the region is
    unbounded), ``point_region`` (the region of each input point), ``furthest_site``, and the
    inherited ``ridge_dict``; ``scipy.spatial.voronoi_plot_2d`` draws it.

    The diagram is unique even where the Delaunay triangulation is not: triangles whose
    circumcircles coincide exactly (exact incircle zero across their common edge: grids,
    points on a circle) are one Voronoi vertex, and the edges inside such a group are not
    ridges. Every such decision is exact. The vertex coordinates are the only constructed
    numbers: each is the circumcentre of one triangle of its group (the best-conditioned one),
    computed in floating point relative to one of its corners, and ``vertex_error[i]`` bounds
    the distance from ``vertices[i]`` to the true centre (a proven bound, a few units in the
    last place of the triangle's size times its conditioning; +inf only for triangles so flat
    that floating point cannot bound the centre).

    As in scipy, exact duplicates share their representative's region; ``regions`` starts with
    the empty region of Qhull's point at infinity (option ``Qz``, in scipy's default options
    and not in incremental mode); ``furthest_site=True`` gives the furthest-site diagram, where
    only the hull's corners have (unbounded) regions and every other point an empty one.
    ``incremental``, ``add_points`` and ``close`` work as in Delaunay; ``qhull_options`` as
    there (``QJ`` and other options tingrow cannot honour raise ValueError).

    Examples
    --------
    >>> import numpy as np
    >>> import tingrow
    >>> grid = np.array([(x, y) for x in range(3) for y in range(3)], dtype=float)
    >>> vor = tingrow.Voronoi(grid)
    >>> vor.vertices  # four, not eight: each unit square is one circle
    array([[0.5, 0.5],
           [1.5, 0.5],
           [0.5, 1.5],
           [1.5, 1.5]])
    >>> vor.regions[vor.point_region[4]]  # the centre point's region, counter-clockwise
    [0, 1, 3, 2]
    >>> len(vor.ridge_points)  # no ridge across a square's diagonal
    12
    >>> bool(vor.vertex_error.max() < 1e-13)
    True
    """

    def __init__(
        self,
        points,
        furthest_site=False,
        incremental=False,
        qhull_options=None,
        *,
        duplicates="first",
        threads=1,
    ):
        options = _options(
            qhull_options,
            ("Qbb", "Qc", "Qz"),
            "Voronoi",
            ("Qc", "Qz"),
            incremental=incremental,
        )
        self.furthest_site = bool(furthest_site)
        self._empty_region = "Qz" in options and not self.furthest_site
        self._engine = {"duplicates": duplicates, "threads": threads}
        self._incremental = bool(incremental)
        self._build(_points64(points, "Voronoi"))

    def _build(self, points64):
        n = points64.shape[0]
        if self.furthest_site:
            triangles, halfedges, pairs = _furthest_triangulation(points64)
            dual = None
            representative = np.arange(n, dtype=np.int64)
            representative[pairs[:, 0]] = pairs[:, 1]
            self.triangulation = None
        else:
            tri, dual = _core._voronoi_triangulation(points64, **self._engine)
            representative = tri.vertex_of.astype(np.int64)
            self.triangulation = tri
        if dual is None:
            dual = _core._voronoi(points64, triangles, halfedges)
        # One region per distinct point, in the dual's walk order (scipy's order is free;
        # this one keeps the lists' shared ints near each other in memory).
        order = dual["region_order"]
        distinct = order[representative[order] == order]
        self._points = points64
        self.ndim = 2
        self.npoints = n
        self.min_bound, self.max_bound = _bounds(points64)
        self.vertices = dual["vertices"]
        self.vertex_error = dual["vertex_error"]
        self.ridge_points = np.ascontiguousarray(dual["ridge_points"], dtype=np.intc)
        # scipy's two lists of lists are made on first use (see `regions`).
        self._ridge_array = dual["ridge_vertices"]
        self._region_csr = (dual["region_start"], dual["region_end"], dual["region"], distinct)
        self._ridge_vertices = None
        self._regions = None
        offset = 1 if self._empty_region else 0
        region_of = np.full(n, -1, dtype=np.intp)
        region_of[distinct] = np.arange(offset, offset + distinct.size, dtype=np.intp)
        self.point_region = region_of[representative]
        self._ridge_dict = None
        self._qhull = None


    @property
    def regions(self):
        """The Voronoi regions (lists of vertex indices, -1 where unbounded), as in scipy.

        Like ``ridge_vertices``, made on first use from the arrays the exact dual gave (about
        as long as the dual itself for millions of points); the lists share their int objects.
        """
        if self._regions is None:
            starts, ends, flat, distinct = self._region_csr
            with _no_gc():  # millions of small lists, none in a cycle
                self._regions = _core._id_lists(starts, ends, flat, distinct, self._empty_region)
        return self._regions

    @regions.setter
    def regions(self, value):
        self._regions = value

    @property
    def ridge_vertices(self):
        """The ridges' vertex pairs (lists ``[i, j]``, -1 for an infinite end), as in scipy."""
        if self._ridge_vertices is None:
            rv = self._ridge_array
            starts = np.arange(0, 2 * len(rv), 2, dtype=np.int32)
            rows = np.arange(len(rv), dtype=np.int32)
            with _no_gc():
                self._ridge_vertices = _core._id_lists(starts, starts + 2, rv.ravel(), rows, False)
        return self._ridge_vertices

    @ridge_vertices.setter
    def ridge_vertices(self, value):
        self._ridge_vertices = value


class ConvexHull(_Incremental, scipy.spatial.ConvexHull):
    """Convex hull of 2-D points, computed exactly by tingrow.

    A subclass of ``scipy.spatial.ConvexHull`` with scipy's 2-D fields: ``vertices`` (the
    corners, counter-clockwise), ``simplices`` (the edges ``[a, b]``, counter-clockwise, so the
    inside is on the left), ``neighbors`` (entry k: the edge opposite vertex k), ``equations``
    (``[nx, ny, offset]`` with the outward unit normal, negative inside), ``area`` (the
    perimeter, as scipy's 2-D "area"), ``volume`` (the enclosed area), ``coplanar`` and
    ``good``.

    Which points are corners is decided by exact orientations (Akl–Toussaint filter and
    Andrew's monotone chain): a point on the boundary between two corners is not a vertex (as
    in Qhull); with option ``Qc`` it is listed in ``coplanar`` as ``[point, edge, nearest
    vertex]``, and so are exact duplicates of boundary points. Option ``QGn`` (``QG-n``) marks
    in ``good`` the edges that point ``n`` sees (does not see) strictly, point ``n`` left out
    of the hull, as Qhull does. ``incremental``, ``add_points`` and ``close`` work as in
    Delaunay (the hull is recomputed, O(n) plus a sort of the points outside the filter;
    edges that survive keep their place, new edges follow them in the order of their
    later-added end, as Qhull, adding points one at a time, appends them); other
    options raise ValueError as there.

    Examples
    --------
    >>> import numpy as np
    >>> import tingrow
    >>> square = np.array([[0, 0], [1, 0], [2, 0], [2, 2], [0, 2], [1, 1]], dtype=float)
    >>> hull = tingrow.ConvexHull(square)
    >>> hull.vertices  # (1, 0) lies on an edge: not a corner
    array([0, 2, 3, 4], dtype=int32)
    >>> hull.area, hull.volume  # perimeter and area in 2-D, as in scipy
    (8.0, 4.0)
    >>> tingrow.ConvexHull(square, qhull_options="Qc").coplanar
    array([[1, 0, 0]], dtype=int32)
    """

    def __init__(self, points, incremental=False, qhull_options=None):
        options = _options(qhull_options, (), "ConvexHull", ("Qc",), incremental=incremental)
        self._list_coplanar = "Qc" in options
        good = [_GOOD.match(t) for t in options if _GOOD.match(t)]
        if len(good) > 1:
            raise ValueError("qhull_options: give QGn (or QG-n) at most once")
        self._good_point = int(good[0].group(2)) if good else None
        self._good_visible = not (good and good[0].group(1) == "-")
        self._incremental = bool(incremental)
        self.simplices = None
        self._build(_points64(points, "ConvexHull"))

    def _build(self, points64):
        n = points64.shape[0]
        g = self._good_point
        if g is not None and not 0 <= g < n:
            raise ValueError(f"qhull_options QG{g}: there is no point {g} ({n} points)")
        boundary, corner, pairs = _hull(points64, g)
        vertices = np.ascontiguousarray(boundary[corner], dtype=np.intc)
        h = vertices.size
        edges = np.column_stack([vertices, np.roll(vertices, -1)])
        order = np.arange(h)
        if self.simplices is not None:
            # Incremental, as Qhull adds the new points one at a time in order: edges that
            # survive keep their order, and each new edge follows in the order its later end
            # was added (its larger index; the two edges a point makes in cycle order). A
            # final hull edge is an edge of every hull between, once both its ends are in:
            # every point is on its closed left and none beyond its ends on its line.
            old = {(int(a), int(b)): i for i, (a, b) in enumerate(self.simplices.tolist())}
            late = len(old) + h * np.maximum(edges[:, 0], edges[:, 1]).astype(np.int64)
            rank = np.array([old.get((int(a), int(b)), -1) for a, b in edges.tolist()], dtype=np.int64)
            rank = np.where(rank >= 0, rank, late + np.arange(h))
            order = np.argsort(rank, kind="stable")
        position = np.empty(h, dtype=np.intp)
        position[order] = np.arange(h)
        simplices = np.ascontiguousarray(edges[order], dtype=np.intc)
        # Edge i of the cycle is [v_i, v_i+1]: opposite v_i is the next edge, opposite v_i+1
        # the previous one.
        cyc = np.arange(h)
        neighbors = np.column_stack([position[(cyc + 1) % h], position[(cyc - 1) % h]])[order]
        a = points64[simplices[:, 0]]
        b = points64[simplices[:, 1]]
        d = b - a
        length = np.hypot(d[:, 0], d[:, 1])
        normal = np.column_stack([d[:, 1], -d[:, 0]]) / length[:, None]
        offset = -np.einsum("ij,ij->i", normal, a)
        origin = points64[vertices[0]]
        pa, pb = a - origin, b - origin
        self._points = points64
        self.ndim = 2
        self.npoints = n
        self.min_bound, self.max_bound = _bounds(points64)
        self._vertices = vertices
        self.simplices = simplices
        self.neighbors = np.ascontiguousarray(neighbors, dtype=np.intc)
        self.equations = np.ascontiguousarray(np.column_stack([normal, offset]), dtype=np.double)
        self.nsimplex = h
        self.area = math.fsum(length.tolist())
        self.volume = 0.5 * math.fsum((pa[:, 0] * pb[:, 1] - pa[:, 1] * pb[:, 0]).tolist())
        self.coplanar = (
            self._coplanar_points(points64, boundary, corner, pairs, position)
            if self._list_coplanar
            else np.empty((0, 3), dtype=np.intc)
        )
        if g is None:
            self.good = None
        else:
            sign = _core._orient(
                points64,
                np.ascontiguousarray(simplices[:, 0], dtype=np.int32),
                np.ascontiguousarray(simplices[:, 1], dtype=np.int32),
                np.full(h, g, dtype=np.int32),
            )
            visible = sign < 0
            self.good = visible if self._good_visible else ~visible
        self._qhull = None

    @staticmethod
    def _coplanar_points(points64, boundary, corner, pairs, position):
        """Qc: [point, edge, nearest vertex of the edge] for the boundary points that are not
        corners and for exact duplicates of boundary points."""
        h = boundary.size
        # The cycle edge each boundary point lies on: the one starting at the last corner.
        last_corner = np.maximum.accumulate(np.where(corner, np.arange(h), 0))
        edge_of_corner = np.cumsum(corner) - 1  # cycle index of the edge starting at a corner
        cycle_edge = edge_of_corner[last_corner]
        corners = boundary[corner]
        rows = []
        on_edge = {}
        for k in np.flatnonzero(~corner).tolist():
            e = int(cycle_edge[k])
            a, b = corners[e], corners[(e + 1) % corners.size]
            p = points64[boundary[k]]
            nearer_b = np.hypot(*(p - points64[b])) < np.hypot(*(p - points64[a]))
            rows.append([int(boundary[k]), int(position[e]), int(b if nearer_b else a)])
            on_edge[int(boundary[k])] = rows[-1]
        where = {int(v): int(position[e]) for e, v in enumerate(corners.tolist())}
        for dup, kept in pairs.tolist():
            if kept in where:
                rows.append([dup, where[kept], kept])
            elif kept in on_edge:
                rows.append([dup, on_edge[kept][1], on_edge[kept][2]])
        if not rows:
            return np.empty((0, 3), dtype=np.intc)
        return np.ascontiguousarray(np.array(rows), dtype=np.intc)


def _coplanar(vertex_of, simplices):
    """scipy's ``coplanar``: [point, a simplex of its vertex, its vertex] per merged duplicate."""
    n = vertex_of.shape[0]
    merged = np.flatnonzero(vertex_of != np.arange(n, dtype=vertex_of.dtype))
    if merged.size == 0:
        return np.empty((0, 3), dtype=np.intc)
    representative = vertex_of[merged]
    flat = simplices.ravel()
    simplex_of = np.full(n, -1, dtype=np.intc)
    simplex_of[flat] = np.arange(flat.size, dtype=np.intc) // 3
    return np.ascontiguousarray(
        np.column_stack([merged, simplex_of[representative], representative]), dtype=np.intc
    )


def _paraboloid(points64):
    """Scale and shift of the lifted coordinate, as Qhull's option Qbb chooses them: the lift
    ``scale * (x² + y²) + shift`` spans [0, max |coordinate|]."""
    with np.errstate(all="ignore"):
        lifted = np.einsum("ij,ij->i", points64, points64)
        low, high = float(lifted.min()), float(lifted.max())
        top = float(np.abs(points64).max())
        if not (np.isfinite(low) and np.isfinite(high)) or high <= low or top == 0.0:
            return 1.0, 0.0
        scale = top / (high - low)
        return scale, -low * scale


def _equations(points64, simplices, scale, shift):
    """Hyperplanes [normal, offset] of the lifted triangles, unit normals pointing down (the
    outside of the lower hull), as Qhull gives them: a lifted point below the plane of its
    triangle has positive distance. Used by scipy's ``find_simplex`` walk."""
    with np.errstate(all="ignore"):
        xy = points64[simplices]  # (m, 3, 2)
        z = scale * np.einsum("ijk,ijk->ij", xy, xy) + shift
        lifted = np.concatenate([xy, z[:, :, None]], axis=2)  # (m, 3, 3)
        normal = -np.cross(lifted[:, 1] - lifted[:, 0], lifted[:, 2] - lifted[:, 0])
        normal /= np.linalg.norm(normal, axis=1)[:, None]
        offset = -np.einsum("ij,ij->i", normal, lifted[:, 0])
        return np.ascontiguousarray(np.column_stack([normal, offset]), dtype=np.double)
