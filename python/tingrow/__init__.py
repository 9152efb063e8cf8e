"""tingrow: exact, fast 2-D Delaunay triangulation by triangulation growth.

NumPy in, NumPy out::

    >>> import numpy as np
    >>> import tingrow
    >>> tri = tingrow.triangulate([[0, 0], [4, 0], [0, 3], [4, 3], [2, 1]])
    >>> tri.triangles.shape
    (4, 3)
    >>> tingrow.check(tri.points, tri.triangles).is_valid()
    True

``tingrow.Delaunay``, ``tingrow.Voronoi`` and ``tingrow.ConvexHull`` are drop-ins for
``scipy.spatial``'s classes in 2-D (they need scipy, and are imported on first use).
Everything else needs only NumPy.
"""

from tingrow._core import (
    AllCollinearError,
    CancelledError,
    CancelToken,
    CheckReport,
    ConstraintOutOfRangeError,
    ConstraintsCrossError,
    CoordinateSpreadError,
    InternalError,
    LengthMismatchError,
    MissingZError,
    NonFiniteError,
    PointCloud,
    Problem,
    ReadError,
    Stats,
    TooFewPointsError,
    TooManyPointsError,
    ThreadPoolError,
    TriangleLimitError,
    Triangulation,
    TriangulationError,
    ZeroLengthConstraintError,
    __version__,
    check,
    read_points,
    triangulate,
)
from tingrow._raster import rasterize

__all__ = [
    "AllCollinearError",
    "CancelToken",
    "CancelledError",
    "CheckReport",
    "ConstraintOutOfRangeError",
    "ConstraintsCrossError",
    "ConvexHull",
    "CoordinateSpreadError",
    "Delaunay",
    "InternalError",
    "LengthMismatchError",
    "MissingZError",
    "NonFiniteError",
    "PointCloud",
    "Problem",
    "ReadError",
    "Stats",
    "ThreadPoolError",
    "TooFewPointsError",
    "TooManyPointsError",
    "TriangleLimitError",
    "Triangulation",
    "TriangulationError",
    "Voronoi",
    "ZeroLengthConstraintError",
    "__version__",
    "check",
    "rasterize",
    "read_points",
    "triangulate",
]


_SCIPY_NAMES = ("ConvexHull", "Delaunay", "Voronoi")


def __getattr__(name: str):
    # scipy is optional and slow to import: load the drop-ins only when one is asked for.
    if name in _SCIPY_NAMES:
        from tingrow import _scipy

        value = getattr(_scipy, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'tingrow' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_SCIPY_NAMES))
