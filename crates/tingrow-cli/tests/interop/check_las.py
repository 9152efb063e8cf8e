"""Independent reader check of LAS/LAZ written by `tingrow generate`: laspy (with lazrs) must
read it, and its coordinates, classes and intensities must equal the CSV the same generator
wrote (full-precision decimals). Usage: check_las.py POINTS.las|laz SAME_POINTS.csv N"""
import sys

import laspy
import numpy as np

las_path, csv_path, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
las = laspy.read(las_path)
assert las.header.point_count == n, (las.header.point_count, n)
assert las.header.version.major == 1 and las.header.version.minor == 4, las.header.version
csv = np.loadtxt(csv_path, delimiter=",", skiprows=1)
assert csv.shape == (n, 5), csv.shape
for k, name in enumerate("xyz"):
    got = np.asarray(las[name], dtype=np.float64)
    assert np.array_equal(got, csv[:, k]), f"{name} differs: max {np.abs(got - csv[:, k]).max()}"
assert np.array_equal(np.asarray(las.classification), csv[:, 3].astype(np.uint8))
assert np.array_equal(np.asarray(las.intensity), csv[:, 4].astype(np.uint16))
# Header bounds enclose the points, as the spec requires.
for k, name in enumerate("xyz"):
    assert las.header.mins[k] <= csv[:, k].min() + 1e-9 and las.header.maxs[k] >= csv[:, k].max() - 1e-9
wkt = [v for v in las.header.vlrs if v.record_id == 2112]
assert wkt and 'AUTHORITY["EPSG","28992"]' in wkt[0].string, "WKT CRS record missing"
print(f"laspy read {n} points; x, y, z, classification, intensity and CRS agree")
