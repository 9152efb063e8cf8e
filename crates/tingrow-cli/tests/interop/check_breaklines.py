"""Independent reader check of the constrained edges tingrow marks: the PLY `edge` element
(plyfile) and the GeoPackage `constrained_edges` attribute (pyogrio / GDAL) name the same
edges (by coordinates), every marked edge is an edge of a triangle, and every marked edge lies
on one of the breakline segments given (collinear within rounding, between its ends).
Usage: check_breaklines.py TIN.ply TIN.gpkg LINES.geojson MIN_EDGES"""
import json
import sys

import numpy as np
import plyfile
import pyogrio
import shapely

ply_path, gpkg_path, lines_path, min_edges = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])

ply = plyfile.PlyData.read(ply_path)
v = ply["vertex"]
xy = np.column_stack([v["x"], v["y"]])
faces = np.vstack(ply["face"]["vertex_indices"])
edge = ply["edge"]
marked = {tuple(sorted((tuple(xy[a]), tuple(xy[b])))) for a, b in zip(edge["vertex1"], edge["vertex2"])}
assert len(marked) >= min_edges, (len(marked), min_edges)
face_edges = set()
for t in faces:
    for k in range(3):
        face_edges.add(tuple(sorted((tuple(xy[t[k]]), tuple(xy[t[(k + 1) % 3]])))))
assert marked <= face_edges, "a marked edge is no edge of a triangle"

meta, _, wkb, fields = pyogrio.raw.read(gpkg_path, layer="tin", return_fids=True)
bits_column = fields[list(meta["fields"]).index("constrained_edges")]
from_gpkg = set()
for geom, bits in zip(shapely.from_wkb(wkb), bits_column):
    ring = np.asarray(geom.exterior.coords)[:, :2]
    for k in range(3):
        if int(bits) & (1 << k):
            from_gpkg.add(tuple(sorted((tuple(ring[k]), tuple(ring[k + 1])))))
assert from_gpkg == marked, (len(from_gpkg), len(marked))

segments = []
for f in json.load(open(lines_path))["features"]:
    g = shapely.geometry.shape(f["geometry"])
    rings = [g] if g.geom_type == "LineString" else [g.exterior, *g.interiors]
    for r in rings:
        c = np.asarray(r.coords)[:, :2]
        segments += [shapely.LineString([c[i], c[i + 1]]) for i in range(len(c) - 1)]
lines = shapely.MultiLineString(segments)
for a, b in marked:
    assert lines.distance(shapely.Point(a)) < 1e-6 and lines.distance(shapely.Point(b)) < 1e-6, (a, b)
    mid = shapely.Point((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
    assert lines.distance(mid) < 1e-6, (a, b)
print(f"ok: {len(marked)} constrained edges")
