"""Writes breakline shapefiles with GDAL (pyogrio), an independent writer, for the CLI's
Shapefile reader: the two lines of the breaklines test as PolyLineZ (lines.shp) and PolygonZ
(rings.shp), the same in 2-D (lines2d.shp: PolyLine, rings2d.shp: Polygon), and bad ones:
points.shp (Point), empty.shp (a PolyLine layer without features).
Usage: write_shapefiles.py LINES.geojson OUTDIR"""
import json
import sys
from pathlib import Path

import numpy as np
import pyogrio.raw
import shapely

lines_path, out = sys.argv[1], Path(sys.argv[2])
features = json.load(open(lines_path))["features"]
geoms = [shapely.geometry.shape(f["geometry"]) for f in features]
line = [g for g in geoms if g.geom_type == "LineString"]
ring = [g for g in geoms if g.geom_type == "Polygon"]
assert line and ring


def write(name, geometries, geometry_type):
    wkb = np.array([shapely.to_wkb(g) for g in geometries], dtype=object)
    ids = np.arange(len(geometries), dtype=np.int32)
    pyogrio.raw.write(
        str(out / name), wkb, [ids], ["id"], driver="ESRI Shapefile", geometry_type=geometry_type,
        crs="EPSG:7415",
    )


write("lines.shp", line, "LineString Z")
write("rings.shp", ring, "Polygon Z")
write("lines2d.shp", [shapely.force_2d(g) for g in line], "LineString")
write("rings2d.shp", [shapely.force_2d(g) for g in ring], "Polygon")
write("points.shp", [shapely.Point(85702.0, 447200.0)], "Point")
write("empty.shp", [], "LineString")
for name in ["lines.shp", "rings.shp", "points.shp", "empty.shp"]:
    assert (out / name).is_file() and (out / name).with_suffix(".shx").is_file(), name
print("ok")
