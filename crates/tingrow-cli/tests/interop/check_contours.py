"""Contours that tingrow wrote, compared with matplotlib's tricontour on the same triangles:
for every level, the same number of lines, the same number of closed ones, and the same
crossing points (each of ours within a tiny distance of one of matplotlib's and back). The
TIN is read from a PLY (plyfile), the lines from a GeoPackage (pyogrio) or GeoJSON (json).
Every level must be base + k * interval and no vertex may sit exactly on a level (where the
two libraries' rules at a vertex differ), which the caller's base ensures.
Usage: check_contours.py LINES.gpkg|LINES.geojson MESH.ply INTERVAL BASE"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.path import Path
from matplotlib.tri import Triangulation
from plyfile import PlyData
from scipy.spatial import cKDTree

lines_path, mesh_path = sys.argv[1], sys.argv[2]
interval, base = float(sys.argv[3]), float(sys.argv[4])
ply = PlyData.read(mesh_path)
v = ply["vertex"]
x, y, z = (np.asarray(v[k], dtype=np.float64) for k in "xyz")
tris = np.vstack(ply["face"]["vertex_indices"]).astype(np.int64)

if lines_path.endswith(".gpkg"):
    import pyogrio
    import shapely

    _, _, wkb, fields = pyogrio.raw.read(lines_path, layer="contours", return_fids=True)
    elev = np.asarray(fields[0], dtype=np.float64)
    coords = [shapely.get_coordinates(g) for g in shapely.from_wkb(wkb)]
else:
    doc = json.load(open(lines_path))
    elev = np.array([f["properties"]["elevation"] for f in doc["features"]], dtype=np.float64)
    coords = [np.asarray(f["geometry"]["coordinates"], dtype=np.float64) for f in doc["features"]]

used = np.unique(tris)
zmin, zmax = z[used].min(), z[used].max()
k = np.arange(np.ceil((zmin - base) / interval), np.floor((zmax - base) / interval) + 1)
levels = base + k * interval
levels = levels[(levels >= zmin) & (levels <= zmax)]
assert not np.isin(z[used], levels).any(), "a vertex is on a level; choose another base"
assert set(np.unique(elev)) <= set(levels), "an elevation is not a level"

extent = max(x.max() - x.min(), y.max() - y.min())
tol = 1e-9 * max(extent, np.abs(np.concatenate([x, y])).max())
tri = Triangulation(x, y, tris)
fig, ax = plt.subplots()
cs = ax.tricontour(tri, z, levels=levels)
compared = 0
for i, level in enumerate(levels):
    path = cs.get_paths()[i]
    theirs, closed_theirs = [], 0
    if len(path.vertices):
        codes = path.codes if path.codes is not None else np.full(len(path.vertices), Path.LINETO)
        starts = np.flatnonzero(codes == Path.MOVETO).tolist() + [len(codes)]
        for s, e in zip(starts[:-1], starts[1:]):
            piece = path.vertices[s:e]
            if codes[e - 1] == Path.CLOSEPOLY:
                closed_theirs += 1
                piece = piece[:-1]
            theirs.append(piece)
    ours = [c for c, el in zip(coords, elev) if el == level]
    closed_ours = sum(1 for c in ours if len(c) > 2 and (c[0] == c[-1]).all())
    assert len(ours) == len(theirs), (level, len(ours), len(theirs))
    assert closed_ours == closed_theirs, (level, closed_ours, closed_theirs)
    if not ours:
        continue
    a = np.vstack(ours)
    b = np.vstack(theirs)
    da, _ = cKDTree(b).query(a)
    db, _ = cKDTree(a).query(b)
    assert da.max() <= tol and db.max() <= tol, (level, da.max(), db.max(), tol)
    compared += 1
assert compared > 0, "no level had lines"
print("ok", len(coords), "lines at", compared, "levels agree with matplotlib")
