"""The drop-in for ``scipy.spatial.Delaunay`` (2-D), computed by tingrow, never by Qhull.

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

__all__ = ["Delaunay"]


class Delaunay(scipy.spatial.Delaunay):
    """Delaunay triangulation of 2-D points, computed exactly by tingrow.

    A subclass of ``scipy.spatial.Delaunay`` with the same attributes and methods, so
    ``LinearNDInterpolator(tri, values)``, ``CloughTocher2DInterpolator(tri, values)``,
    ``tri.find_simplex(xi)`` and ``tri.transform`` work unchanged. Differences from scipy:

    * every input point is a vertex except exact duplicates, which are listed in
      ``coplanar`` as ``[point, simplex, representative vertex]`` (Qhull drops points near
      others too, and fails on flat input with QH6154/QH6013);
    * the triangles are the Delaunay triangulation exactly (cocircular ties broken
      consistently), ``simplices`` counter-clockwise;
    * ``furthest_site=True`` and ``incremental=True`` are not supported (ValueError);
      ``qhull_options`` is accepted and ignored, as there is no Qhull;
    * only 2-D: (n, 3) input raises ValueError pointing to ``tingrow.triangulate``;
    * degenerate input raises ``tingrow.TriangulationError`` subclasses (``ValueError``)
      instead of ``scipy.spatial.QhullError``.

    The keyword-only ``algorithm``, ``duplicates`` and ``threads`` are those of
    ``tingrow.triangulate``; ``triangulation`` holds its result (``stats``, ``hull``, ...).
    ``z`` (one value per point) is carried for ``duplicates="highest"``/``"lowest"`` and for
    ``triangulation.interpolate`` / ``tingrow.rasterize``; ``points`` stays (n, 2).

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
        if furthest_site:
            raise ValueError(
                "tingrow.Delaunay computes the nearest-site Delaunay triangulation only; "
                "furthest_site=True is not supported"
            )
        if incremental:
            raise ValueError(
                "tingrow.Delaunay has no incremental mode: triangulate all the points again "
                "(tingrow.Delaunay(np.vstack([tri.points, new_points])))"
            )
        del qhull_options  # accepted for compatibility: there is no Qhull to pass it to
        array = _core._points_array(points, "points")
        if array.shape[1] == 3:
            raise ValueError(
                "tingrow.Delaunay is the 2-D drop-in for scipy.spatial.Delaunay, but points has "
                f"shape {array.shape}; for x, y, z data use tingrow.triangulate(points), which "
                "triangulates x, y and carries z"
            )
        # Like scipy: the points as contiguous doubles (no copy if they already are); the
        # triangulation is made of exactly these coordinates.
        points64 = np.ascontiguousarray(array, dtype=np.double)
        source = points64
        if z is not None:
            # z rides along for the duplicate policy and for interpolation
            # (self.triangulation.interpolate); .points stays (n, 2), scipy's meaning.
            z = np.asarray(z, dtype=np.double)
            if z.shape != (points64.shape[0],):
                raise ValueError(
                    f"z must have one value per point, shape ({points64.shape[0]},), "
                    f"got {z.shape}"
                )
            source = np.column_stack([points64, z])
        tri = _core.triangulate(
            source, algorithm=algorithm, duplicates=duplicates, threads=threads
        )
        self.triangulation = tri
        self._fill(points64, tri)

    def _fill(self, points64, tri):
        """Sets every field scipy's Delaunay methods read (see FINDINGS: scipy interop)."""
        n = points64.shape[0]
        simplices = np.ascontiguousarray(tri.triangles, dtype=np.intc)
        neighbors = np.ascontiguousarray(tri.neighbors, dtype=np.intc)
        self._points = points64
        self.ndim = 2
        self.npoints = n
        self.min_bound = points64.min(axis=0)
        self.max_bound = points64.max(axis=0)
        self.simplices = simplices
        self.neighbors = neighbors
        self.nsimplex = simplices.shape[0]
        self.furthest_site = False
        self.good = np.ones(self.nsimplex, dtype=np.intc)
        self.coplanar = _coplanar(tri.vertex_of, simplices)
        self.paraboloid_scale, self.paraboloid_shift = _paraboloid(points64)
        self.equations = _equations(
            points64, simplices, self.paraboloid_scale, self.paraboloid_shift
        )
        self._transform = None
        self._vertex_to_simplex = None
        self._vertex_neighbor_vertices = None
        self._qhull = None

    def add_points(self, points, restart=False):
        """Not supported: tingrow.Delaunay has no incremental mode (raises ValueError)."""
        raise ValueError(
            "tingrow.Delaunay has no incremental mode: triangulate all the points again "
            "(tingrow.Delaunay(np.vstack([tri.points, new_points])))"
        )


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
