"""Independent reader check of OBJ and OFF TINs: trimesh reads both, they hold the same
vertices and faces as the PLY, and the OBJ's .prj holds the CRS WKT when expected.
Usage: check_obj_off.py MESH.obj MESH.off MESH.ply [prj]"""
import os
import sys

import numpy as np
import plyfile
import trimesh

obj_path, off_path, ply_path = sys.argv[1:4]
ply = plyfile.PlyData.read(ply_path)
v = ply["vertex"].data
ref_v = np.column_stack([v["x"], v["y"], v["z"]])
ref_f = np.vstack(ply["face"].data["vertex_indices"])
for path in (obj_path, off_path):
    mesh = trimesh.load(path, process=False)
    assert mesh.faces.shape == ref_f.shape, (path, mesh.faces.shape, ref_f.shape)
    assert np.array_equal(mesh.faces, ref_f), f"{path}: faces differ from the PLY"
    assert np.array_equal(np.asarray(mesh.vertices, dtype=np.float64), ref_v), f"{path}: vertices differ from the PLY"
if len(sys.argv) > 4 and sys.argv[4] == "prj":
    prj = os.path.splitext(obj_path)[0] + ".prj"
    text = open(prj).read()
    assert text.startswith(("COMPD_CS[", "PROJCS[", "GEOGCS[")) and "EPSG" in text, text[:80]
print(f"trimesh read OBJ and OFF: {len(ref_v)} vertices and {len(ref_f)} faces, identical to the PLY")
