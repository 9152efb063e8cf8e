"""tingrow.read_points: the shared Rust readers, checked against laspy, plyfile and NumPy."""

from __future__ import annotations

import laspy
import numpy as np
import plyfile
import pytest
from conftest import assert_valid, data_file

import tingrow

LAZ = "lidar_delft_small/small.laz"
CSV = "lidar_delft_small/small_xyz.csv"


@pytest.fixture(scope="module")
def laspy_cloud():
    las = laspy.read(data_file(LAZ))
    return np.c_[las.x, las.y, las.z], np.asarray(las.classification), np.asarray(las.intensity)


def test_laz_matches_laspy(laspy_cloud):
    xyz, classification, intensity = laspy_cloud
    cloud = tingrow.read_points(data_file(LAZ))
    assert len(cloud) == 39233 and cloud.has_z
    np.testing.assert_array_equal(cloud.xyz, xyz)
    np.testing.assert_array_equal(cloud.classification, classification)
    np.testing.assert_array_equal(cloud.intensity, intensity)
    assert cloud.xy.dtype == np.float64 and cloud.xy.shape == (39233, 2) and cloud.xy.flags.c_contiguous
    assert cloud.classification.dtype == np.uint8 and cloud.intensity.dtype == np.uint16
    assert cloud.crs["epsg"] == 7415
    assert cloud.source["format"] == "laz" and cloud.source["las_version"] == "1.4"
    assert cloud.source["las_point_format"] == 8 and cloud.source["points_in_file"] == 39233
    assert "PointCloud(39233 points, format='laz'" in repr(cloud)


def test_the_csv_copy_reads_the_same_points():
    laz = tingrow.read_points(data_file(LAZ))
    csv = tingrow.read_points(data_file(CSV))
    np.testing.assert_array_equal(csv.xyz, laz.xyz)
    np.testing.assert_array_equal(csv.xyz, np.loadtxt(data_file(CSV), delimiter=",", skiprows=1))
    assert csv.classification is None and csv.crs is None and csv.source["format"] == "csv"


def test_class_filter_matches_laspy(laspy_cloud):
    xyz, classification, _ = laspy_cloud
    ground = tingrow.read_points(data_file(LAZ), classes=[2])
    keep = classification == 2
    np.testing.assert_array_equal(ground.xyz, xyz[keep])
    assert ground.source["filtered_out"] == int((~keep).sum()) and len(ground) == 18392
    both = tingrow.read_points(data_file(LAZ), classes=(2, 9))
    assert len(both) == 18392 + 7


def test_the_lidar_sample_triangulates_validly_with_each_duplicate_policy():
    cloud = tingrow.read_points(data_file(LAZ))
    for policy in ("first", "last", "highest", "lowest"):
        tri = tingrow.triangulate(cloud.xyz, duplicates=policy)
        assert_valid(cloud.xy, tri.triangles)
        assert len(tri.triangles) == 78430 and tri.stats.duplicates == 1  # data/README.md
    # The one duplicate has two different z: the policies pick different representatives.
    dup = np.flatnonzero(tingrow.triangulate(cloud.xyz).vertex_of != np.arange(len(cloud)))
    assert len(dup) == 1


def test_ply_matches_plyfile(tmp_path):
    rng = np.random.default_rng(70)
    n = 1000
    vertex = np.empty(n, dtype=[("x", "f8"), ("y", "f8"), ("z", "f4"), ("intensity", "u2")])
    vertex["x"], vertex["y"] = rng.random(n) * 100, rng.random(n) * 100
    vertex["z"] = rng.random(n).astype("f4")
    vertex["intensity"] = rng.integers(0, 60000, n)
    for text in (False, True):
        path = tmp_path / f"points-{text}.ply"
        plyfile.PlyData([plyfile.PlyElement.describe(vertex, "vertex")], text=text).write(str(path))
        cloud = tingrow.read_points(path)
        np.testing.assert_array_equal(cloud.xy, np.c_[vertex["x"], vertex["y"]])
        np.testing.assert_array_equal(cloud.z, vertex["z"].astype(np.float64))
        np.testing.assert_array_equal(cloud.intensity, vertex["intensity"])
        assert_valid(cloud.xy, tingrow.triangulate(cloud.xy).triangles)


def test_text_options(tmp_path):
    path = tmp_path / "points.txt"
    data = np.random.default_rng(71).random((50, 4))
    np.savetxt(path, data, delimiter=";")
    cloud = tingrow.read_points(path, columns=(2, 3, 0), header=False, delimiter=";")
    np.testing.assert_allclose(cloud.xyz, data[:, [2, 3, 0]], rtol=1e-15)
    two = tmp_path / "xy.csv"
    two.write_text("east,north\n0,0\n1,0\n0,1\n")
    cloud = tingrow.read_points(two, columns=("east", "north"))
    assert not cloud.has_z and cloud.xy.tolist() == [[0, 0], [1, 0], [0, 1]]
    np.testing.assert_array_equal(cloud.z, 0.0)
    no_extension = tmp_path / "points"
    no_extension.write_text("x,y\n0,0\n1,0\n0,1\n")
    assert len(tingrow.read_points(no_extension, format="csv")) == 3


def test_missing_file_is_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"\[Errno 2\] no such file: '.*missing\.laz'") as info:
        tingrow.read_points(tmp_path / "missing.laz")
    assert info.value.filename.endswith("missing.laz") and info.value.kind == "not-found"
    assert info.value.errno == 2


def test_parse_errors_name_the_line(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("x,y,z\n0,0,1\n1,0,2\n1,x,3\n")
    with pytest.raises(tingrow.ReadError) as info:
        tingrow.read_points(path)
    assert isinstance(info.value, OSError)
    assert info.value.kind == "parse" and info.value.line == 4 and "line 4" in str(info.value)
    assert str(path) in str(info.value) and "\n" not in str(info.value) and info.value.path == str(path)


def test_truncated_and_corrupt_laz_are_errors_not_crashes(tmp_path):
    raw = data_file(LAZ).read_bytes()
    for name, content in {
        "truncated.laz": raw[: len(raw) // 2],
        "header-only.laz": raw[:400],
        "garbage.laz": raw[:375] + bytes(range(256)) * 40,
        "empty.laz": b"",
    }.items():
        path = tmp_path / name
        path.write_bytes(content)
        with pytest.raises(tingrow.ReadError) as info:
            tingrow.read_points(path)
        assert info.value.kind in {"truncated", "corrupt", "unsupported", "io"}, (name, info.value.kind)


def test_bad_options_are_value_errors(tmp_path):
    with pytest.raises(ValueError, match="classes"):
        tingrow.read_points(data_file(LAZ), classes=[300])
    with pytest.raises(ValueError, match="format: unknown value 'shp'"):
        tingrow.read_points(data_file(LAZ), format="shp")
    with pytest.raises(ValueError, match="columns"):
        tingrow.read_points(data_file(CSV), columns=("x",))
    with pytest.raises(ValueError, match="delimiter"):
        tingrow.read_points(data_file(CSV), delimiter=";;")
    unknown = tmp_path / "points.shp"
    unknown.write_text("")
    with pytest.raises(tingrow.ReadError) as info:
        tingrow.read_points(unknown)
    assert info.value.kind == "unknown-format"


def test_reading_can_be_cancelled():
    token = tingrow.CancelToken()
    token.cancel()
    with pytest.raises(tingrow.CancelledError):
        tingrow.read_points(data_file(LAZ), cancel=token)
