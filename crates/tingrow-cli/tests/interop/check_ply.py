"""Independent reader check of a binary PLY TIN written by `tingrow triangulate`: plyfile and
trimesh must read it; coordinates are float64; every triangle is counter-clockwise; LAS
attributes and the CRS comment are present when expected.
Usage: check_ply.py MESH.ply N_VERTICES N_TRIANGLES [las]"""
import sys

import numpy as np
import plyfile
import trimesh

path, nv, nt = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
from_las = len(sys.argv) > 4 and sys.argv[4] == "las"
ply = plyfile.PlyData.read(path)
assert not ply.text and ply.byte_order == "<", "expected binary little-endian"
v = ply["vertex"].data
assert len(v) == nv, (len(v), nv)
for name in "xyz":
    assert v.dtype[name] == np.dtype("<f8"), (name, v.dtype[name])
faces = np.vstack(ply["face"].data["vertex_indices"])
assert faces.shape == (nt, 3), faces.shape
x, y = v["x"], v["y"]
a, b, c = faces[:, 0], faces[:, 1], faces[:, 2]
cross = (x[b] - x[a]) * (y[c] - y[a]) - (y[b] - y[a]) * (x[c] - x[a])
assert (cross > 0).all(), f"{(cross <= 0).sum()} triangles not counter-clockwise"
assert len(np.unique(faces)) == nv, "every vertex is used"
if from_las:
    assert v.dtype["classification"] == np.dtype("u1") and v.dtype["intensity"] == np.dtype("<u2")
    assert any(c.startswith("crs EPSG:") for c in ply.comments), ply.comments
mesh = trimesh.load(path, process=False)
assert len(mesh.faces) == nt and len(mesh.vertices) == nv
print(f"plyfile and trimesh read {nv} vertices (float64) and {nt} counter-clockwise triangles")
