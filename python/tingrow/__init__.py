"""tingrow: exact, fast 2-D Delaunay triangulation by triangulation growth.

NumPy in, NumPy out::

    >>> import numpy as np
    >>> import tingrow
    >>> tri = tingrow.triangulate([[0, 0], [4, 0], [0, 3], [4, 3], [2, 1]])
    >>> tri.triangles.shape
    (4, 3)
    >>> tingrow.check(tri.points, tri.triangles).is_valid()
    True

``tingrow.Delaunay`` is a drop-in for ``scipy.spatial.Delaunay`` in 2-D (it needs scipy,
and is imported on first use). Everything else needs only NumPy.
"""

from tingrow._core import (
    AllCollinearError,
    CancelledError,
    CancelToken,
    CheckReport,
    CoordinateSpreadError,
    LengthMismatchError,
    MissingZError,
    NonFiniteError,
    PointCloud,
    Problem,
    ReadError,
    Stats,
    TooFewPointsError,
    TooManyPointsError,
    TriangleLimitError,
    Triangulation,
    TriangulationError,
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
    "CoordinateSpreadError",
    "Delaunay",
    "LengthMismatchError",
    "MissingZError",
    "NonFiniteError",
    "PointCloud",
    "Problem",
    "ReadError",
    "Stats",
    "TooFewPointsError",
    "TooManyPointsError",
    "TriangleLimitError",
    "Triangulation",
    "TriangulationError",
    "__version__",
    "check",
    "rasterize",
    "read_points",
    "triangulate",
]


def __getattr__(name: str):
    # scipy is optional and slow to import: load the drop-in only when it is asked for.
    if name == "Delaunay":
        from tingrow._scipy import Delaunay

        globals()["Delaunay"] = Delaunay
        return Delaunay
    raise AttributeError(f"module 'tingrow' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | {"Delaunay"})
