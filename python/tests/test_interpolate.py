"""Point location, interpolation and rasters, checked against independent computations:
scipy's LinearNDInterpolator over the same validated triangles (linear), startinpy's
natural-neighbour interpolation (natural, on inputs whose Delaunay triangulation is unique),
brute force (nearest, locate), and rasterio (GDAL) reading what ``tingrow dem`` and
``tingrow.rasterize`` produce."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest
from scipy.interpolate import LinearNDInterpolator

import tingrow
from conftest import REPO, assert_valid, data_file, reference_startinpy

rasterio = pytest.importorskip("rasterio")  # pinned in requirements-dev.txt: never skipped there
import affine  # noqa: E402  (after the importorskip on purpose)

TINGROW = REPO / "target" / "release" / "tingrow"


def random_xyz(n, seed, scale=1000.0):
    rng = np.random.default_rng(seed)
    xy = rng.random((n, 2)) * scale
    z = np.sin(xy[:, 0] / 97.0) * 30.0 + xy[:, 1] * 0.05 + 200.0
    return xy, z


def centres(t, h, w):
    """Cell-centre coordinates of an (h, w) north-up grid with transform `t` (no shear)."""
    cols, rows = np.meshgrid(np.arange(w), np.arange(h))
    return t.c + (cols + 0.5) * t.a, t.f + (rows + 0.5) * t.e


def inside_queries(xy, k, seed, margin=0.1):
    """Random queries inside the box shrunk by `margin` on each side (inside the hull of
    uniform data of this size)."""
    rng = np.random.default_rng(seed)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    span = hi - lo
    return lo + span * (margin + (1 - 2 * margin) * rng.random((k, 2)))


def test_locate_returns_a_containing_triangle_or_minus_one():
    xy, _ = random_xyz(3000, 1)
    tri = tingrow.triangulate(xy)
    assert_valid(xy, tri.triangles)
    rng = np.random.default_rng(2)
    q = rng.random((5000, 2)) * 1200 - 100
    q = np.vstack([q, xy[:50], (xy[tri.triangles[:50, 0]] + xy[tri.triangles[:50, 1]]) / 2])
    t = tri.locate(q)
    assert t.dtype == np.int32 and t.shape == (len(q),)
    inside = t >= 0
    a, b, c = (xy[tri.triangles[t[inside], k]] for k in range(3))
    p = q[inside]

    def orient(u, v, w):
        return (v[:, 0] - u[:, 0]) * (w[:, 1] - u[:, 1]) - (v[:, 1] - u[:, 1]) * (w[:, 0] - u[:, 0])

    tol = -1e-9
    assert (orient(a, b, p) >= tol).all() and (orient(b, c, p) >= tol).all() and (orient(c, a, p) >= tol).all()
    # Outside queries: none of them is inside any triangle (checked on a sample, brute force).
    outside = q[~inside][:200]
    A, B, C = (xy[tri.triangles[:, k]] for k in range(3))
    for point in outside:
        P = np.broadcast_to(point, A.shape)
        covered = (orient(A, B, P) > 1e-9) & (orient(B, C, P) > 1e-9) & (orient(C, A, P) > 1e-9)
        assert not covered.any()
    assert (tri.locate([[np.nan, 1.0]]) == -1).all()


def test_linear_matches_scipy_over_the_same_triangles():
    xy, z = random_xyz(20_000, 3)
    d = tingrow.Delaunay(xy)
    assert_valid(xy, d.simplices)
    q = inside_queries(xy, 50_000, 4, margin=0.0)
    ours = d.triangulation.interpolate(q, values=z)
    theirs = LinearNDInterpolator(d, z)(q)
    assert np.array_equal(np.isnan(ours), np.isnan(theirs))
    ok = ~np.isnan(ours)
    assert ok.sum() > 45_000
    np.testing.assert_allclose(ours[ok], theirs[ok], rtol=1e-9, atol=0)
    # Two threads give the same bits.
    assert np.array_equal(d.triangulation.interpolate(q, values=z, threads=2), ours, equal_nan=True)


def test_natural_matches_startinpy_nni():
    # Random real coordinates: every Delaunay triangulation is unique (no four cocircular).
    xy, z = random_xyz(5000, 5)
    tri = tingrow.triangulate(np.column_stack([xy, z]))
    assert_valid(xy, tri.triangles)
    q = inside_queries(xy, 5000, 6)
    ours = tri.interpolate(q, method="natural")
    with reference_startinpy() as startinpy:
        dt = startinpy.DT()
        dt.insert(np.column_stack([xy, z]))
        assert dt.number_of_vertices() == len(xy)  # nothing snapped
        theirs = dt.interpolate({"method": "NNI"}, q)
    assert not np.isnan(ours).any() and not np.isnan(theirs).any()
    np.testing.assert_allclose(ours, theirs, rtol=1e-9, atol=0)
    # Sibson reproduces linear functions exactly (up to rounding), and differs from linear.
    plane = 3.0 + 0.25 * xy[:, 0] - 0.5 * xy[:, 1]
    nat = tri.interpolate(q, values=plane, method="natural")
    np.testing.assert_allclose(nat, 3.0 + 0.25 * q[:, 0] - 0.5 * q[:, 1], rtol=1e-9, atol=1e-9)
    assert np.abs(ours - tri.interpolate(q)).max() > 1e-6


def test_nearest_is_the_brute_force_nearest_vertex():
    xy, z = random_xyz(2000, 7)
    tri = tingrow.triangulate(xy)
    q = inside_queries(xy, 3000, 8)
    ours = tri.interpolate(q, values=np.arange(len(xy), dtype=float), method="nearest")
    d2 = ((q[:, None, :] - xy[None, :, :]) ** 2).sum(axis=2)
    np.testing.assert_array_equal(ours, d2.argmin(axis=1).astype(float))
    # Exact ties (grid points, queries at cell centres): the smallest input index wins.
    g = np.array([[x, y] for y in range(10) for x in range(10)], dtype=float)
    tg = tingrow.triangulate(g)
    qc = np.array([[x + 0.5, y + 0.5] for y in range(9) for x in range(9)])
    got = tg.interpolate(qc, values=np.arange(100, dtype=float), method="nearest")
    want = [min(i for i in range(100) if ((g[i] - p) ** 2).sum() == 0.5) for p in qc]
    np.testing.assert_array_equal(got, want)


def test_interpolate_errors_are_clear():
    tri = tingrow.triangulate([[0, 0], [1, 0], [0, 1]])
    with pytest.raises(ValueError, match="no z"):
        tri.interpolate([[0.2, 0.2]])
    with pytest.raises(ValueError, match="method: unknown value 'cubic'"):
        tri.interpolate([[0.2, 0.2]], values=[1, 2, 3], method="cubic")
    with pytest.raises(ValueError, match="one number per point"):
        tri.interpolate([[0.2, 0.2]], values=[1, 2])
    with pytest.raises(ValueError, match=r"shape \(k, 2\)"):
        tri.interpolate([0.2, 0.2], values=[1, 2, 3])
    assert tri.interpolate(np.empty((0, 2)), values=[1, 2, 3]).shape == (0,)


def test_delaunay_takes_z_and_keeps_scipy_points():
    xy = np.array([[0, 0], [1, 0], [0, 1], [1, 1], [1, 1]], dtype=float)
    z = np.array([5.0, 6.0, 7.0, 9.0, 8.0])
    d = tingrow.Delaunay(xy, z=z, duplicates="lowest")
    assert d.points.shape == (5, 2)
    assert d.triangulation.vertex_of[3] == 4  # the lower of the two points at (1, 1)
    assert float(d.triangulation.interpolate([[1.0, 1.0]])[0]) == 8.0
    assert_valid(xy, d.simplices)
    with pytest.raises(ValueError, match="one value per point"):
        tingrow.Delaunay(xy, z=z[:3])


def test_write_every_mesh_format(tmp_path):
    xy, z = random_xyz(300, 9)
    tri = tingrow.triangulate(np.column_stack([xy, z]))
    m = len(tri.triangles)
    for name in ["tin.ply", "tin.obj", "tin.off", "tin.geojson", "tin.node", "tin.csv"]:
        written = [pathlib.Path(p) for p in tri.write(tmp_path / name, crs="EPSG:28992")]
        assert all(p.is_file() for p in written)
    from plyfile import PlyData

    ply = PlyData.read(str(tmp_path / "tin.ply"))
    assert ply["face"].count == m
    geo = json.loads((tmp_path / "tin.geojson").read_text())
    assert len(geo["features"]) == m
    assert len(np.loadtxt(tmp_path / "tin.csv", delimiter=",", ndmin=2, skiprows=1)) == m
    assert (tmp_path / "tin.ele").is_file()
    with pytest.raises(ValueError, match="unknown mesh extension"):
        tri.write(tmp_path / "tin.xyz")
    assert not (tmp_path / "tin.xyz").exists()


def test_rasterize_is_what_rasterio_writes_and_reads(tmp_path):
    xy, z = random_xyz(4000, 10)
    tri = tingrow.triangulate(np.column_stack([xy, z]))
    array, transform, crs = tingrow.rasterize(tri, resolution=7.0, crs="EPSG:28992", max_edge=60.0)
    assert isinstance(transform, affine.Affine)
    h, w = array.shape
    # North-up, snapped outward to multiples of 7.
    assert transform.a == 7.0 and transform.e == -7.0
    assert transform.c % 7.0 == 0 and transform.f % 7.0 == 0
    assert transform.c <= xy[:, 0].min() and transform.c + 7 * w >= xy[:, 0].max()
    assert transform.f >= xy[:, 1].max() and transform.f - 7 * h <= xy[:, 1].min()
    cx, cy = centres(transform, h, w)
    expect = tri.interpolate(np.column_stack([cx.ravel(), cy.ravel()])).reshape(h, w)
    keep = tingrow.rasterize(tri, resolution=7.0)[0]
    assert np.array_equal(keep, expect, equal_nan=True)
    assert np.isnan(array).sum() >= np.isnan(expect).sum()
    path = tmp_path / "r.tif"
    with rasterio.open(path, "w", driver="GTiff", width=w, height=h, count=1, dtype="float64",
                       crs=crs, transform=transform, nodata=np.nan) as out:
        out.write(array, 1)
    with rasterio.open(path) as back:
        assert back.crs.to_epsg() == 28992
        assert back.transform == transform
        assert np.array_equal(back.read(1), array, equal_nan=True)
    filled, _, _ = tingrow.rasterize(tri, resolution=7.0, nodata=-1.0, bounds=(100, 100, 300, 250))
    assert filled.shape == (22, 29) and not np.isnan(filled).any()
    for bad, message in [
        (dict(resolution=0.0), "resolution must be a positive"),
        (dict(resolution=-1.0), "resolution must be a positive"),
        (dict(resolution=1.0, bounds=(5, 5, 1, 1)), "xmin < xmax"),
        (dict(resolution=1.0, bounds=(5000, 5000, 6000, 6000)), "do not meet the data"),
        (dict(resolution=1e-4), "cells allowed"),
        (dict(resolution=1.0, method="spline"), "unknown value 'spline'"),
        (dict(resolution=1.0, max_edge=-2.0), "positive length"),
    ]:
        with pytest.raises(ValueError, match=message):
            tingrow.rasterize(tri, **bad)


def run_cli(*args):
    assert TINGROW.is_file(), f"build the CLI first: {TINGROW}"
    return subprocess.run([str(TINGROW), *map(str, args)], capture_output=True, text=True)


def test_dem_geotiff_read_by_rasterio(tmp_path):
    laz = data_file("lidar_delft_small/small.laz")
    out = tmp_path / "dtm.tif"
    r = run_cli("dem", laz, "--class", "2", "--duplicates", "lowest", "--resolution", "0.5",
                "--max-edge", "3", "--threads", "1", "-o", out)
    assert r.returncode == 0, r.stderr
    cloud = tingrow.read_points(laz, classes=[2])
    tri = tingrow.triangulate(cloud.xyz, duplicates="lowest")
    assert_valid(cloud.xy, tri.triangles)
    with rasterio.open(out) as ds:
        assert ds.driver == "GTiff" and ds.count == 1 and ds.dtypes == ("float32",)
        assert ds.nodata == -9999.0
        assert ds.crs.to_epsg() in (28992, 7415)
        assert ds.compression is not None and ds.compression.name.lower() == "deflate"
        t = ds.transform
        assert (t.a, t.e) == (0.5, -0.5) and t.b == 0 and t.d == 0
        assert t.c % 0.5 == 0 and t.f % 0.5 == 0
        band = ds.read(1)
    h, w = band.shape
    cx, cy = centres(t, h, w)
    q = np.column_stack([cx.ravel(), cy.ravel()])
    ours = tri.interpolate(q).reshape(h, w)
    array, transform, _ = tingrow.rasterize(tri, resolution=0.5, max_edge=3.0)
    assert transform == t and array.shape == band.shape
    nodata = band == -9999.0
    assert np.array_equal(nodata, np.isnan(array))
    assert (~nodata).sum() > 0.3 * band.size  # ground only: buildings are holes
    # Cells are the float64 results rounded to float32.
    assert np.array_equal(band[~nodata], ours[~nodata].astype(np.float32))
    # Natural neighbour and nearest too.
    for method in ["natural", "nearest"]:
        o = tmp_path / f"{method}.tif"
        r = run_cli("dem", laz, "--class", "2", "--duplicates", "lowest", "--resolution", "1",
                    "--method", method, "--crs", "EPSG:28992", "--nodata", "-1", "-o", o)
        assert r.returncode == 0, r.stderr
        with rasterio.open(o) as ds:
            assert ds.crs.to_epsg() == 28992 and ds.nodata == -1.0
            band = ds.read(1)
            t = ds.transform
        h, w = band.shape
        cx, cy = centres(t, h, w)
        ours = tri.interpolate(np.column_stack([cx.ravel(), cy.ravel()]), method=method).reshape(h, w)
        empty = np.isnan(ours)
        assert np.array_equal(band == -1.0, empty)
        assert np.array_equal(band[~empty], ours[~empty].astype(np.float32))


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--resolution", "0"], "--resolution"),
        (["--resolution", "-2"], "--resolution"),
        (["--resolution", "1", "--bounds", "85100,446900,85000,447000"], "--bounds"),
        (["--resolution", "1", "--bounds", "0,0,10,10"], "do not meet the data"),
        (["--resolution", "0.0001"], "cells allowed"),
        (["--resolution", "1", "--method", "cubic"], "cubic"),
        (["--resolution", "1", "--max-edge", "0"], "--max-edge"),
        (["--resolution", "1", "--crs", "RD"], "--crs"),
        (["--resolution", "1", "--class", "grund"], "unknown class 'grund'"),
        (["--resolution", "1", "-o", "-"], "standard output"),
    ],
)
def test_dem_bad_input_is_one_line_and_no_file(tmp_path, extra, message):
    laz = data_file("lidar_delft_small/small.laz")
    out = tmp_path / "dem.tif"
    r = run_cli("dem", laz, *extra) if "-o" in extra else run_cli("dem", laz, "-o", out, *extra)
    assert r.returncode in (1, 2), r.stderr
    assert message in r.stderr
    if r.returncode == 1:
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert os.listdir(tmp_path) == []


def test_dem_unwritable_path(tmp_path):
    laz = data_file("lidar_delft_small/small.laz")
    for out in [tmp_path / "missing" / "dem.tif", tmp_path / "dem.png"]:
        r = run_cli("dem", laz, "--resolution", "1", "-o", out)
        assert r.returncode == 1
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert os.listdir(tmp_path) == []
