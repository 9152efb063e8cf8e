"""Several inputs and EPSG-only CRSs, read back with independent readers.

``tingrow.read_points`` with a list reads the files in order and concatenates them, as the CLI
reads several INPUTs (the same ``tingrow_io::concatenate``); mixed CRSs or z raise ``ReadError``
of kind "mixed-inputs". A LAS 1.2 file whose CRS is only GeoTIFF keys (GeoKeyDirectoryTag VLR,
ProjectedCSTypeGeoKey = 28992, as LAStools and older AHN tiles write it), written here with
laspy, gives EPSG:28992 to every output of the CLI: the OBJ's ``.prj`` (parsed by GDAL through
rasterio), the GeoTIFF's GeoKeys (rasterio), the GeoPackage's ``gpkg_spatial_ref_sys`` and the
GeoJSON ``crs`` member (GDAL through pyogrio), the PLY comment (plyfile)."""

from __future__ import annotations

import struct
import subprocess

import numpy as np
import pytest

import tingrow
from conftest import REPO, assert_valid, data_file

laspy = pytest.importorskip("laspy")  # pinned in requirements-dev.txt: never skipped there
rasterio = pytest.importorskip("rasterio")
pyogrio = pytest.importorskip("pyogrio")
plyfile = pytest.importorskip("plyfile")

TINGROW = REPO / "target" / "release" / "tingrow"


def run_cli(*args):
    assert TINGROW.is_file(), f"build the CLI first: {TINGROW}"
    return subprocess.run([str(TINGROW), *map(str, args)], capture_output=True, text=True)


def write_csv(path, xyz):
    path.write_text("x,y,z\n" + "".join(f"{float(x)!r},{float(y)!r},{float(z)!r}\n" for x, y, z in xyz))
    return path


def test_read_points_takes_a_list_read_in_order(tmp_path):
    rng = np.random.default_rng(4)
    xyz = np.round(rng.random((300, 3)) * 100, 2)
    a = write_csv(tmp_path / "a.csv", xyz[:120])
    b = write_csv(tmp_path / "b.csv", xyz[120:])
    for given in ([a, b], (str(a), b)):
        cloud = tingrow.read_points(given)
        assert np.array_equal(cloud.xyz, xyz)
        assert cloud.source["points_in_file"] == 300 and cloud.source["format"] == "csv"
    assert np.array_equal(tingrow.read_points([a]).xyz, tingrow.read_points(a).xyz)
    # Duplicates across files stay; triangulate's policy merges them in the given order.
    again = tingrow.read_points([a, a])
    assert len(again) == 240
    higher = write_csv(tmp_path / "higher.csv", xyz[:120] + [0, 0, 1])
    both = tingrow.read_points([a, higher])
    for policy, expect in [("first", xyz[:120, 2]), ("last", xyz[:120, 2] + 1),
                           ("lowest", xyz[:120, 2]), ("highest", xyz[:120, 2] + 1)]:
        tri = tingrow.triangulate(both.xyz, duplicates=policy)
        assert tri.stats.duplicates == 120
        assert_valid(both.xy, tri.triangles)
        kept = tri.vertex_of[:120]
        assert np.array_equal(both.z[kept], expect), policy
    with pytest.raises(ValueError, match="non-empty list"):
        tingrow.read_points([])
    with pytest.raises(FileNotFoundError):
        tingrow.read_points([a, tmp_path / "missing.csv"])


def test_read_points_takes_folders_and_patterns_sorted_by_name(tmp_path):
    tiles = tmp_path / "tiles"
    tiles.mkdir()
    for c, r in [(1, 0), (0, 1), (0, 0)]:  # written out of name order
        made = run_cli("generate", "-o", tiles / f"{c}_{r}.laz", "--n", "500", "--tile", f"{c},{r}", "-q")
        assert made.returncode == 0, made.stderr
    (tiles / "notes.txt").write_text("not a point file")
    by_name = tingrow.read_points([tiles / "0_0.laz", tiles / "0_1.laz", tiles / "1_0.laz"])
    for given in (tiles, str(tiles), str(tiles / "*.laz"), [tiles / "0_*.laz", tiles / "1_0.laz"]):
        cloud = tingrow.read_points(given)
        assert np.array_equal(cloud.xyz, by_name.xyz), given
        assert cloud.crs["epsg"] == 28992
    assert len(by_name) == 1500
    # The tiles lie side by side: x of 1_0 is 1 km east of 0_0's.
    assert tingrow.read_points(tiles / "1_0.laz").xy[:, 0].min() >= 86_000
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(FileNotFoundError, match="no .las or .laz"):
        tingrow.read_points(empty)
    with pytest.raises(FileNotFoundError, match="no file matches"):
        tingrow.read_points(str(tmp_path / "*.laz"))


def test_read_points_refuses_inputs_that_do_not_go_together(tmp_path):
    laz = data_file("lidar_delft_small/small.laz")  # EPSG:7415
    rd = tmp_path / "rd.las"
    r = run_cli("generate", "-o", rd, "--n", "100", "-q")  # EPSG:28992
    assert r.returncode == 0, r.stderr
    with pytest.raises(tingrow.ReadError, match="mixed CRSs") as info:
        tingrow.read_points([laz, rd])
    assert info.value.kind == "mixed-inputs" and info.value.path == str(rd)
    assert "EPSG:7415" in str(info.value) and "EPSG:28992" in str(info.value)
    xy = tmp_path / "xy.csv"
    xy.write_text("x,y\n0,0\n1,0\n0,1\n")
    with pytest.raises(tingrow.ReadError, match="has no z") as info:
        tingrow.read_points([rd, xy])
    assert info.value.kind == "mixed-inputs"
    # A file without a CRS takes the other's.
    xyz = write_csv(tmp_path / "xyz.csv", [(85700.0, 447200.0, 1.0)])
    assert tingrow.read_points([xyz, rd]).crs["epsg"] == 28992


def test_read_points_takes_class_names_as_the_cli_does():
    laz = data_file("lidar_delft_small/small.laz")
    by_code = tingrow.read_points(laz, classes=[2, 6])
    by_name = tingrow.read_points(laz, classes=["ground", "building"])
    assert np.array_equal(by_code.xyz, by_name.xyz)
    assert set(np.unique(by_name.classification)) == {2, 6}
    with pytest.raises(ValueError, match="unknown class 'grund'"):
        tingrow.read_points(laz, classes=["grund"])


def geokey_las(path, version="1.2", point_format=1):
    """A LAS file whose CRS is only a GeoKeyDirectoryTag (and a GeoAsciiParamsTag citation)
    VLR, as the LAS 1.2 specification puts it: GTModelType projected, RasterType PixelIsArea,
    ProjectedCSTypeGeoKey 28992, VerticalCSTypeGeoKey 5709 (NAP height), GTCitation text."""
    citation = b"Amersfoort / RD New + NAP height|\x00"
    keys = [
        (1024, 0, 1, 1),  # GTModelTypeGeoKey = projected
        (1025, 0, 1, 1),  # GTRasterTypeGeoKey = PixelIsArea
        (1026, 34737, len(citation) - 1, 0),  # GTCitationGeoKey, in the ASCII params
        (3072, 0, 1, 28992),  # ProjectedCSTypeGeoKey
        (4096, 0, 1, 5709),  # VerticalCSTypeGeoKey
    ]
    directory = struct.pack("<4H", 1, 1, 0, len(keys)) + b"".join(
        struct.pack("<4H", *k) for k in keys)
    las = laspy.create(point_format=point_format, file_version=version)
    las.header.scales = [0.001, 0.001, 0.001]
    las.header.offsets = [85000.0, 447000.0, 0.0]
    rng = np.random.default_rng(12)
    n = 2000
    x = 85700.0 + np.round(rng.random(n) * 40, 3)
    y = 447200.0 + np.round(rng.random(n) * 40, 3)
    las.x, las.y = x, y
    las.z = np.round(np.sin(x / 7.0) + (y - 447200.0) * 0.05, 3)
    las.classification = np.where(rng.random(n) < 0.7, 2, 1).astype(np.uint8)
    las.vlrs.append(laspy.VLR("LASF_Projection", 34735, "GeoTiff GeoKeyDirectoryTag", directory))
    las.vlrs.append(laspy.VLR("LASF_Projection", 34737, "GeoTiff GeoAsciiParamsTag", citation))
    las.write(str(path))
    back = laspy.read(str(path))
    assert str(back.header.version) == version
    assert any(v.record_id == 34735 for v in back.header.vlrs)
    return path


def test_las12_geotiff_keys_give_epsg_28992_to_every_output(tmp_path):
    las = geokey_las(tmp_path / "ahn.las")
    cloud = tingrow.read_points(las)
    assert cloud.source["las_version"] == "1.2"
    assert cloud.crs["epsg"] == 28992 and cloud.crs["name"] == "Amersfoort / RD New"
    assert cloud.crs["wkt"].startswith('PROJCS["Amersfoort / RD New"')
    out = tmp_path / "out"
    out.mkdir()
    for name in ["tin.obj", "tin.gpkg", "tin.geojson", "tin.ply"]:
        r = run_cli("triangulate", las, "--class", "ground", "-o", out / name, "-q")
        assert r.returncode == 0, r.stderr
    r = run_cli("check", las, out / "tin.ply", "--class", "ground", "-q")
    assert r.returncode == 0, r.stdout
    # OBJ: the .prj beside it, parsed by GDAL.
    prj = (out / "tin.prj").read_text()
    assert rasterio.crs.CRS.from_wkt(prj).to_epsg() == 28992
    # GeoPackage and GeoJSON, read by GDAL.
    assert pyogrio.read_info(out / "tin.gpkg", layer="tin")["crs"] == "EPSG:28992"
    assert pyogrio.read_info(out / "tin.geojson")["crs"] == "EPSG:28992"
    # PLY: the comment tingrow's reader and other tools find.
    comments = plyfile.PlyData.read(str(out / "tin.ply")).comments
    assert "crs EPSG:28992" in comments, comments
    # GeoTIFF: the GeoKeys, read by GDAL; the same surface as the Python raster.
    r = run_cli("dem", las, "--class", "ground", "--resolution", "1", "-o", out / "dem.tif", "-q")
    assert r.returncode == 0, r.stderr
    with rasterio.open(out / "dem.tif") as ds:
        assert ds.crs.to_epsg() == 28992
        band = ds.read(1)
        transform = ds.transform
    ground = tingrow.read_points(las, classes=["ground"])
    array, t, crs = tingrow.rasterize(ground, resolution=1.0)
    assert crs == "EPSG:28992" and t == transform
    empty = np.isnan(array)
    assert np.array_equal(band == -9999.0, empty)
    assert np.array_equal(band[~empty], array[~empty].astype(np.float32))
    # Contours, in both line formats.
    for name in ["contours.gpkg", "contours.geojson"]:
        r = run_cli("contours", las, "--class", "ground", "--interval", "0.5", "-o", out / name, "-q")
        assert r.returncode == 0, r.stderr
        info = pyogrio.read_info(out / name)
        assert info["crs"] == "EPSG:28992" and info["features"] > 0
    # `info` reports it too.
    r = run_cli("info", las, "--format", "json", "-q")
    assert '"epsg": 28992' in r.stdout


def test_triangulation_write_geopackage_read_by_gdal(tmp_path):
    rng = np.random.default_rng(5)
    xyz = rng.random((500, 3)) * [100, 100, 10]
    tri = tingrow.triangulate(xyz)
    path = tmp_path / "tin.gpkg"
    assert [str(p) for p in tri.write(path, crs="EPSG:28992")] == [str(path)]
    info = pyogrio.read_info(path, layer="tin")
    assert info["crs"] == "EPSG:28992" and info["features"] == len(tri.triangles)
    assert info["geometry_type"] == "Polygon Z"
    with pytest.raises(ValueError, match="unknown mesh format 'x{64} ... \\(200 characters\\)'"):
        tri.write(tmp_path / "t.ply", format="x" * 200)
