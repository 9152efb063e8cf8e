"""``tingrow.rasterize``: a north-up grid of values interpolated over a TIN, with its
``affine.Affine`` transform and CRS, ready for ``rasterio``.

The extent, the cell centres and the interpolation are the core's (the same as
``tingrow dem``): the data's box or ``bounds`` snapped outward to multiples of
``resolution`` (GDAL's ``-tap``), each cell's value taken at its centre, NaN (or ``nodata``)
outside the convex hull and in triangles with an edge longer than ``max_edge``.
"""

from __future__ import annotations

import numpy as np

from tingrow import _core

__all__ = ["rasterize"]


def _source_triangulation(source, threads):
    """(Triangulation, crs) of a Triangulation, tingrow.Delaunay, PointCloud or (n, 3) array."""
    if isinstance(source, _core.Triangulation):
        return source, None
    inner = getattr(source, "triangulation", None)
    if isinstance(inner, _core.Triangulation):  # tingrow.Delaunay
        return inner, None
    if isinstance(source, _core.PointCloud):
        crs = source.crs
        label = None
        if crs is not None:
            label = f"EPSG:{crs['epsg']}" if crs.get("epsg") else crs.get("wkt")
        points = source.xyz if source.has_z else source.xy
        return _core.triangulate(points, threads=threads), label
    return _core.triangulate(source, threads=threads), None


def rasterize(
    source,
    *,
    resolution,
    bounds=None,
    method="linear",
    values=None,
    max_edge=None,
    nodata=np.nan,
    crs=None,
    threads=1,
):
    """Interpolates a TIN on a north-up grid: returns ``(array, transform, crs)``.

    ``source`` is a :class:`Triangulation`, a :class:`tingrow.Delaunay`, a
    :class:`PointCloud` (from :func:`read_points`) or an (n, 3) array of x, y, z (both
    triangulated here). ``values`` (one per point) default to the points' z. ``method`` is
    ``"linear"``, ``"natural"`` (Sibson) or ``"nearest"``. ``bounds`` is
    ``(xmin, ymin, xmax, ymax)``. Cells without data get ``nodata`` (NaN by default).

    ``array`` is (rows, cols) float64 with row 0 at the top (largest y); ``transform`` is
    the ``affine.Affine`` of the cell corners; ``crs`` is the one given, else the point
    file's (``"EPSG:n"`` or WKT), else None. ``rasterio.open(path, "w", driver="GTiff",
    width=cols, height=rows, count=1, dtype=array.dtype, crs=crs, transform=transform)``
    writes it.

    >>> import numpy as np, tingrow
    >>> xyz = np.array([[0, 0, 0], [4, 0, 4], [0, 4, 8], [4, 4, 12]], dtype=float)
    >>> array, transform, crs = tingrow.rasterize(xyz, resolution=2.0, crs="EPSG:28992")
    >>> array
    array([[ 7.,  9.],
           [ 3.,  5.]])
    >>> transform.c, transform.f, transform.a, transform.e
    (0.0, 4.0, 2.0, -2.0)
    """
    from affine import Affine

    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)):
        raise TypeError(f"threads must be an int, got {type(threads).__name__}")
    tri, source_crs = _source_triangulation(source, int(threads))
    if bounds is not None:
        bounds = tuple(float(v) for v in bounds)
        if len(bounds) != 4:
            raise ValueError(f"bounds must be (xmin, ymin, xmax, ymax), got {len(bounds)} numbers")
    array, x_min, y_max, cell = _core._rasterize(
        tri.points,
        tri.triangles,
        tri.halfedges,
        values,
        float(resolution),
        bounds,
        method,
        None if max_edge is None else float(max_edge),
        int(threads),
    )
    if not (isinstance(nodata, float) and np.isnan(nodata)):
        array[np.isnan(array)] = nodata
    transform = Affine(cell, 0.0, x_min, 0.0, -cell, y_max)
    return array, transform, crs if crs is not None else source_crs
