"""Independent reader check of Triangle's .node/.ele pair: the `triangle` package's own loader
reads it, with the same vertices and faces as the PLY.
Usage: check_triangle.py DIR NAME MESH.ply"""
import sys

import numpy as np
import plyfile
import triangle

directory, name, ply_path = sys.argv[1:4]
data = triangle.load(directory, name)
ply = plyfile.PlyData.read(ply_path)
v = ply["vertex"].data
faces = np.vstack(ply["face"].data["vertex_indices"])
assert np.array_equal(data["vertices"], np.column_stack([v["x"], v["y"]])), "vertices differ"
assert np.array_equal(data["vertex_attributes"][:, 0], v["z"]), "z attribute differs"
assert np.array_equal(data["triangles"], faces), "triangles differ"
print(f"triangle.load read {len(faces)} triangles, identical to the PLY")
