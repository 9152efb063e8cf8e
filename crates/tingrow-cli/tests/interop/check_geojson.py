"""Independent reader check of a GeoJSON TIN: a FeatureCollection of Polygon features, each
valid by shapely with a counter-clockwise exterior ring (RFC 7946), whose areas add up to the
union's and to the convex hull's (no overlaps, no gaps). Coordinates must equal the input's.
The input points come from a CSV (x,y first) or, read with laspy, from a LAS/LAZ file with an
optional class filter.
Usage: check_geojson.py MESH.geojson N_TRIANGLES POINTS.csv|POINTS.laz [CLASS|-] [EPSG]"""
import json
import math
import sys

import numpy as np
import shapely
from shapely.geometry import MultiPoint, shape

path, nt, points_csv = sys.argv[1], int(sys.argv[2]), sys.argv[3]
doc = json.load(open(path))
assert doc["type"] == "FeatureCollection"
feats = doc["features"]
assert len(feats) == nt, (len(feats), nt)
polys = []
for f in feats:
    g = f["geometry"]
    assert f["type"] == "Feature" and g["type"] == "Polygon", g["type"]
    ring = g["coordinates"][0]
    assert len(ring) == 4 and ring[0] == ring[-1], ring
    p = shape(g)
    assert p.is_valid, shapely.is_valid_reason(p)
    assert p.exterior.is_ccw, "ring not counter-clockwise"
    polys.append(p)
if points_csv.endswith((".las", ".laz")):
    import laspy

    las = laspy.read(points_csv)
    pts = np.column_stack([np.asarray(las.x, dtype=np.float64), np.asarray(las.y, dtype=np.float64)])
    if len(sys.argv) > 4 and sys.argv[4] != "-":
        pts = pts[np.asarray(las.classification) == int(sys.argv[4])]
else:
    pts = np.loadtxt(points_csv, delimiter=",", skiprows=1)[:, :2]
known = {(float(x), float(y)) for x, y in pts}
for f in feats[: min(len(feats), 2000)]:
    for x, y, *_ in f["geometry"]["coordinates"][0]:
        assert (x, y) in known, f"({x!r}, {y!r}) is not an input point: precision lost"
total = math.fsum(p.area for p in polys)
union = shapely.union_all(polys).area
hull = MultiPoint([tuple(p) for p in pts]).convex_hull.area
assert abs(total - union) <= 1e-9 * hull, (total, union)
assert abs(total - hull) <= 1e-9 * hull, (total, hull)
if len(sys.argv) > 5:
    assert doc["crs"]["properties"]["name"] == f"urn:ogc:def:crs:EPSG::{sys.argv[5]}", doc.get("crs")
print(f"json + shapely: {nt} valid counter-clockwise polygons tiling the convex hull exactly")
