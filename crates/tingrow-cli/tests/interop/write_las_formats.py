"""Writes one small LAS file per (version, point format) with laspy, for the reader test:
LAS 1.2 with point formats 0-3, 1.3 with 4-5, 1.4 with 6-10, and a LAZ copy of each. Points
lie on a 10 x 10 grid (x = 1000 + i, y = 2000 + j, z = i * j / 10) with class 2 on the left half
and 6 on the right, intensity = 10 * i + j.
Usage: write_las_formats.py OUT_DIR"""
import os
import sys

import laspy
import numpy as np

out = sys.argv[1]
i, j = np.meshgrid(np.arange(10), np.arange(10), indexing="ij")
i, j = i.ravel(), j.ravel()
for version, formats in (("1.2", (0, 1, 2, 3)), ("1.3", (4, 5)), ("1.4", (6, 7, 8, 9, 10))):
    for pf in formats:
        las = laspy.create(point_format=pf, file_version=version)
        las.header.scales = [0.01, 0.01, 0.01]
        las.header.offsets = [1000.0, 2000.0, 0.0]
        las.x = 1000.0 + i
        las.y = 2000.0 + j
        las.z = i * j / 10.0
        las.classification = np.where(i < 5, 2, 6).astype(np.uint8)
        las.intensity = (10 * i + j).astype(np.uint16)
        for ext in ("las", "laz"):
            las.write(os.path.join(out, f"v{version}_pf{pf}.{ext}"))
print("written")
