"""Independent reader check of a GeoPackage that tingrow wrote, with GDAL (through pyogrio)
and with SQLite itself (Python's sqlite3): the layer, its geometry type, CRS and feature
count as GDAL reports them; the GeoPackage pragmas and tables; the R-tree spatial index as
GDAL writes it (virtual table, gpkg_extensions row, triggers) with one entry per feature
whose box holds the feature. With a reference GeoJSON (the same TIN written by tingrow), the
set of triangles must be equal, coordinates exact.
Usage: check_gpkg.py FILE.gpkg LAYER GEOMETRY_TYPE N_FEATURES EPSG|- [REFERENCE.geojson]"""
import json
import sqlite3
import sys

import numpy as np
import pyogrio
import shapely

path, layer, gtype, n = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
epsg = None if sys.argv[5] == "-" else int(sys.argv[5])

layers = pyogrio.list_layers(path)
assert [str(l[0]) for l in layers] == [layer], layers
info = pyogrio.read_info(path, layer=layer)
assert info["driver"] == "GPKG", info
assert info["geometry_type"] == gtype, info["geometry_type"]
assert info["features"] == n, (info["features"], n)
if epsg is None:
    assert info["crs"] is None, info["crs"]
else:
    assert info["crs"] == f"EPSG:{epsg}", info["crs"]
assert info["capabilities"]["fast_spatial_filter"], "GDAL sees no spatial index"

_, fids, wkb, field_data = pyogrio.raw.read(path, layer=layer, return_fids=True)
shapes = shapely.from_wkb(wkb)
assert len(shapes) == n
if layer == "contours":
    names = list(info["fields"])
    assert names == ["elevation"], names

db = sqlite3.connect(path)
q = lambda sql, *a: db.execute(sql, a).fetchall()
assert q("PRAGMA application_id")[0][0] == 0x47504B47
assert q("PRAGMA user_version")[0][0] == 10400
assert q("PRAGMA integrity_check")[0][0] == "ok"
assert q("SELECT data_type, srs_id FROM gpkg_contents WHERE table_name = ?", layer)[0][0] == "features"
srs = q("SELECT srs_id FROM gpkg_geometry_columns WHERE table_name = ?", layer)[0][0]
ids = {r[0] for r in q("SELECT srs_id FROM gpkg_spatial_ref_sys")}
assert {-1, 0, 4326} <= ids and srs in ids, (ids, srs)
if epsg is not None:
    org, code, wkt = q("SELECT organization, organization_coordsys_id, definition FROM gpkg_spatial_ref_sys WHERE srs_id = ?", srs)[0]
    assert (org, code) == ("EPSG", epsg) and wkt.startswith(("PROJCS", "COMPD_CS", "GEOGCS")), (org, code, wkt[:40])
ext = q("SELECT table_name, column_name, extension_name, scope FROM gpkg_extensions")
assert ext == [(layer, "geom", "gpkg_rtree_index", "write-only")], ext
rtree = f"rtree_{layer}_geom"
sql = q("SELECT sql FROM sqlite_master WHERE name = ?", rtree)[0][0]
assert "USING rtree(id, minx, maxx, miny, maxy)" in sql, sql
triggers = sorted(r[0] for r in q("SELECT name FROM sqlite_master WHERE type = 'trigger' AND tbl_name = ?", layer))
want = sorted(f"{rtree}_{s}" for s in ["insert", "update2", "update4", "update5", "update6", "update7", "delete"])
assert triggers == want, triggers
boxes = {r[0]: r[1:] for r in q(f'SELECT id, minx, maxx, miny, maxy FROM "{rtree}"')}
assert len(boxes) == n, (len(boxes), n)
b = shapely.bounds(shapes)  # minx, miny, maxx, maxy
for fid, (x0, y0, x1, y1) in zip(fids, b):
    mx0, mx1, my0, my1 = boxes[int(fid)]
    # The R-tree stores 32-bit floats rounded outward.
    assert mx0 <= x0 and mx1 >= x1 and my0 <= y0 and my1 >= y1, (fid, boxes[int(fid)], (x0, y0, x1, y1))

if len(sys.argv) > 6:
    ref = json.load(open(sys.argv[6]))["features"]
    key = lambda ring: tuple(sorted(tuple(map(float, p)) for p in ring[:-1]))
    want = sorted(key(f["geometry"]["coordinates"][0]) for f in ref)
    got = sorted(key(shapely.get_coordinates(s, include_z=True).tolist()) for s in shapes)
    assert got == want, "the GeoPackage's triangles differ from the GeoJSON's"
    for s in shapes[:2000]:
        assert s.exterior.is_ccw
print("ok", path, layer, n)
